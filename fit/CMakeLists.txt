# The offline side, one target per concern:
#   lvst::btf          BTF data sets: readers, validation, the sample store, writers
#   lvst::groundtruth  the ray tracer that makes ground-truth BTFs (`lvst gen`)
#   lvst::fit          the LVST fitter, the height estimate, evaluation and baselines
# The fitter and the evaluation read data sets and never depend on the ray tracer.
add_subdirectory(btf)
add_subdirectory(groundtruth)
add_subdirectory(fitter)
