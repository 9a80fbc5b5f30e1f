#pragma once
// The application's headless GL 3.3+ core context (OSMesa). Kept apart from consumer_gl.cpp:
// <GL/osmesa.h> brings the system <GL/gl.h>, which must not meet the application's glad header.
using GlProc = void (*)();

// Creates the context and makes it current; false when OSMesa cannot.
bool create_osmesa_context();
// OSMesaGetProcAddress, for the application's loader and for lvst::gl::GlApi alike.
GlProc osmesa_proc_address(const char* name);
void destroy_osmesa_context();
