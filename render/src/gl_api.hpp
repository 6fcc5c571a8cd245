// The GL and OSMesa entry points the renderer uses, loaded from libOSMesa when the first Renderer is made
// (dlopen), not when formsim starts. libOSMesa brings llvmpipe and libLLVM with it: linked, the dynamic
// loader relocated them at every start of every formsim command (about 90 % of the loader's work, most of
// `formsim --version`), rendering or not. Loaded on first use, only `formsim render`, `formsim run` with a
// video and the Python package's render calls pay for them. The header's prototypes give the types only.
#pragma once
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

namespace formsim::render {

struct GlApi {
  // OSMesa
  decltype(&::OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;
  decltype(&::OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&::OSMesaPixelStore) PixelStore = nullptr;
  decltype(&::OSMesaDestroyContext) DestroyContext = nullptr;
  // GL 1.x
  decltype(&::glGetString) GetString = nullptr;
  decltype(&::glGetIntegerv) GetIntegerv = nullptr;
  decltype(&::glGetError) GetError = nullptr;
  decltype(&::glViewport) Viewport = nullptr;
  decltype(&::glEnable) Enable = nullptr;
  decltype(&::glDisable) Disable = nullptr;
  decltype(&::glMatrixMode) MatrixMode = nullptr;
  decltype(&::glLoadIdentity) LoadIdentity = nullptr;
  decltype(&::glOrtho) Ortho = nullptr;
  decltype(&::glClearColor) ClearColor = nullptr;
  decltype(&::glClear) Clear = nullptr;
  decltype(&::glFinish) Finish = nullptr;
  decltype(&::glEnableClientState) EnableClientState = nullptr;
  decltype(&::glDisableClientState) DisableClientState = nullptr;
  decltype(&::glVertexPointer) VertexPointer = nullptr;
  decltype(&::glColorPointer) ColorPointer = nullptr;
  decltype(&::glDrawElements) DrawElements = nullptr;
  // GL 1.4 and framebuffer objects (GL 3.0 / ARB_framebuffer_object)
  decltype(&::glBlendFuncSeparate) BlendFuncSeparate = nullptr;
  decltype(&::glGenFramebuffers) GenFramebuffers = nullptr;
  decltype(&::glDeleteFramebuffers) DeleteFramebuffers = nullptr;
  decltype(&::glBindFramebuffer) BindFramebuffer = nullptr;
  decltype(&::glCheckFramebufferStatus) CheckFramebufferStatus = nullptr;
  decltype(&::glFramebufferRenderbuffer) FramebufferRenderbuffer = nullptr;
  decltype(&::glBlitFramebuffer) BlitFramebuffer = nullptr;
  decltype(&::glGenRenderbuffers) GenRenderbuffers = nullptr;
  decltype(&::glDeleteRenderbuffers) DeleteRenderbuffers = nullptr;
  decltype(&::glBindRenderbuffer) BindRenderbuffer = nullptr;
  decltype(&::glRenderbufferStorageMultisample) RenderbufferStorageMultisample = nullptr;
};

// The entry points, loaded once (thread-safe); throws std::runtime_error naming the library and what is
// missing when libOSMesa cannot be loaded or lacks one of them.
const GlApi& Gl();

}  // namespace formsim::render
