#!/usr/bin/env python3
"""Draws docs/images/conventions_frame.png, the side view of the frame in docs/model.md:
heights, layers, the view ray's lookups q_n = p + h_n t(wo), a shadow lookup along wi, and a
layer's extent beyond the capture window. Run: python3 docs/images/make_conventions_figure.py
(Debian: python3-matplotlib)."""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

WINDOW = 16.0                      # texels
HEIGHTS = [6.0, 4.0, 2.0, 0.0]     # layers 1..4, top first; the bottom one opaque
THETA_O, THETA_I = 50.0, 35.0      # view and light polar angles in the X-Z plane
P = 6.0                            # the pixel: where the view ray meets h = 0
THETA_MAX = 60.0                   # most oblique training view, for the extent

def t(theta_deg, sign):            # t(w).x for a direction in the X-Z plane
    return sign * math.tan(math.radians(theta_deg))

fig, ax = plt.subplots(figsize=(8.0, 4.2), dpi=110)
ax.set_aspect("equal")
top = HEIGHTS[0]
reach = top * math.tan(math.radians(THETA_MAX))
for n, h in enumerate(HEIGHTS):
    opaque = n == len(HEIGHTS) - 1
    grow = h * math.tan(math.radians(THETA_MAX))
    ax.plot([-grow, WINDOW + grow], [h, h], color="0.2" if opaque else "0.45",
            lw=2.2 if opaque else 1.2, ls="-" if opaque else "--")
    label = f"layer {n + 1}, h = {h:g}" + (": the reference plane, opaque" if opaque else "")
    ax.text(WINDOW + grow + 0.4, h, label, va="center", fontsize=8)
# The reference plane h = 0 is the bottom layer here; the window on it.
ax.annotate("", xy=(0, -1.0), xytext=(WINDOW, -1.0),
            arrowprops=dict(arrowstyle="<->", color="tab:blue"))
ax.text(WINDOW / 2, -1.6, "capture window (the images' pixels)",
        ha="center", va="top", fontsize=8, color="tab:blue")
ax.annotate("", xy=(-reach, -1.0), xytext=(0, -1.0),
            arrowprops=dict(arrowstyle="<->", color="tab:green"))
ax.text(-reach / 2, -1.6, "layer 1 beyond the window:\nh_1 tan(theta) of the most\noblique training view",
        ha="center", va="top", fontsize=7.5, color="tab:green")

# View ray through pixel p, towards the camera at theta_o (wo points to the camera, -X side).
to = t(THETA_O, -1.0)
xs = [P + h * to for h in HEIGHTS]
ax.plot([P, P + (top + 2.5) * to], [0, top + 2.5], color="tab:red", lw=1.6)
ax.annotate("wo (to the camera)", xy=(P + (top + 2.5) * to, top + 2.5),
            xytext=(P + (top + 2.5) * to + 0.3, top + 3.0), fontsize=8, color="tab:red")
for n, (x, h) in enumerate(zip(xs, HEIGHTS)):
    ax.plot(x, h, "o", color="tab:red", ms=4)
    ax.text(x + 0.25, h + 0.25, f"q{n + 1}", fontsize=8, color="tab:red")
ax.text(P + 0.3, -0.55, "p", fontsize=9, color="tab:red")
# theta_o measured from Z at p.
ax.plot([P, P], [0, 3.0], color="0.6", lw=0.8)
ax.text(P + 0.15, 3.05, "Z", fontsize=8, color="0.4")
ax.text(P - 1.0, 2.3, r"$\theta_o$", fontsize=9, color="tab:red")

# Light reaching q3 (layer 3) through the layers above, towards the light at theta_i (+X side).
ti = t(THETA_I, 1.0)
q3, h3 = xs[2], HEIGHTS[2]
ax.plot([q3, q3 + (top + 2.5 - h3) * ti], [h3, top + 2.5], color="tab:orange", lw=1.4)
ax.annotate("wi (to the light)", xy=(q3 + (top + 2.5 - h3) * ti, top + 2.5),
            xytext=(q3 + (top + 2.5 - h3) * ti + 0.3, top + 2.6), fontsize=8, color="tab:orange")
for m in range(2):
    hm = HEIGHTS[m]
    x = q3 + (hm - h3) * ti
    ax.plot(x, hm, "s", color="tab:orange", ms=4)
ax.text(q3 + (HEIGHTS[1] - h3) * ti + 1.6, 0.5 * (HEIGHTS[0] + HEIGHTS[1]),
        "shadow lookups q3 + (h_m - h_3) t(wi)", va="center", fontsize=7.5, color="tab:orange")

ax.text(-reach, -5.6, "X = +column (side view; Y into the page). "
        "q_n = p + h_n t(wo), t(w) = (w.x / w.z, w.y / w.z)", fontsize=8)
ax.set_xlim(-reach - 1.5, WINDOW + reach + 6.5)
ax.set_ylim(-6.1, top + 3.6)
ax.axis("off")
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "conventions_frame.png")
fig.savefig(out, bbox_inches="tight")
print(out)
