#include "gl_api.hpp"

#include <dlfcn.h>

#include <stdexcept>
#include <string>

namespace formsim::render {
namespace {

// The library's soname, from the one the build found (render/CMakeLists.txt); Debian 12: libOSMesa.so.8.
#ifndef FORMSIM_OSMESA_SONAME
#define FORMSIM_OSMESA_SONAME "libOSMesa.so.8"
#endif
constexpr const char* kLibrary = FORMSIM_OSMESA_SONAME;

GlApi Load() {
  // RTLD_LOCAL: its symbols (and libLLVM's) stay out of the global scope; never unloaded.
  void* lib = dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL);
  if (!lib) {
    const char* why = dlerror();
    throw std::runtime_error(std::string("the renderer needs ") + kLibrary + " (Debian: libosmesa6): " +
                             (why ? why : "dlopen failed"));
  }
  auto osmesa = [&](auto& fn, const char* name) {
    fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, name));
    if (!fn) throw std::runtime_error(std::string(kLibrary) + " has no " + name);
  };
  GlApi gl;
  osmesa(gl.CreateContextAttribs, "OSMesaCreateContextAttribs");
  osmesa(gl.MakeCurrent, "OSMesaMakeCurrent");
  osmesa(gl.PixelStore, "OSMesaPixelStore");
  osmesa(gl.DestroyContext, "OSMesaDestroyContext");
  decltype(&::OSMesaGetProcAddress) proc = nullptr;
  osmesa(proc, "OSMesaGetProcAddress");
  // GL functions through OSMesa's own lookup: its GL, never a libGL's that might be loaded beside it.
  auto fn = [&](auto& f, const char* name) {
    f = reinterpret_cast<std::remove_reference_t<decltype(f)>>(proc(name));
    if (!f) throw std::runtime_error(std::string(kLibrary) + " does not provide " + name);
  };
  fn(gl.GetString, "glGetString");
  fn(gl.GetIntegerv, "glGetIntegerv");
  fn(gl.GetError, "glGetError");
  fn(gl.Viewport, "glViewport");
  fn(gl.Enable, "glEnable");
  fn(gl.Disable, "glDisable");
  fn(gl.MatrixMode, "glMatrixMode");
  fn(gl.LoadIdentity, "glLoadIdentity");
  fn(gl.Ortho, "glOrtho");
  fn(gl.ClearColor, "glClearColor");
  fn(gl.Clear, "glClear");
  fn(gl.Finish, "glFinish");
  fn(gl.EnableClientState, "glEnableClientState");
  fn(gl.DisableClientState, "glDisableClientState");
  fn(gl.VertexPointer, "glVertexPointer");
  fn(gl.ColorPointer, "glColorPointer");
  fn(gl.DrawElements, "glDrawElements");
  fn(gl.BlendFuncSeparate, "glBlendFuncSeparate");
  fn(gl.GenFramebuffers, "glGenFramebuffers");
  fn(gl.DeleteFramebuffers, "glDeleteFramebuffers");
  fn(gl.BindFramebuffer, "glBindFramebuffer");
  fn(gl.CheckFramebufferStatus, "glCheckFramebufferStatus");
  fn(gl.FramebufferRenderbuffer, "glFramebufferRenderbuffer");
  fn(gl.BlitFramebuffer, "glBlitFramebuffer");
  fn(gl.GenRenderbuffers, "glGenRenderbuffers");
  fn(gl.DeleteRenderbuffers, "glDeleteRenderbuffers");
  fn(gl.BindRenderbuffer, "glBindRenderbuffer");
  fn(gl.RenderbufferStorageMultisample, "glRenderbufferStorageMultisample");
  return gl;
}

}  // namespace

const GlApi& Gl() {
  static const GlApi api = Load();  // a throw leaves it unset: the next call tries again
  return api;
}

}  // namespace formsim::render
