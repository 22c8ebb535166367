// The OpenGL 4.5 core entry points the preview uses, as a table of function pointers
// filled at run time from the current backend's GetProcAddress (OSMesaGetProcAddress or
// eglGetProcAddress).
//
// Why a table instead of linking libGL/libOpenGL with GL_GLEXT_PROTOTYPES: libOSMesa
// carries its own GL dispatch (Mesa's glapi) and exports the same gl* symbols as glvnd's
// libOpenGL, which dispatches only to glvnd vendors (EGL, GLX), never to OSMesa. Linking
// both makes the symbol that wins depend on link order, and a call through the wrong one
// silently does nothing. Pointers asked of the backend that owns the current context
// always reach that context, and the binary does not depend on libGL at all (Mesa 25.1
// removed OSMesa; the EGL build must stand alone).
#pragma once

#include <GL/glcorearb.h>

#include <functional>

namespace render {

// X(Name, NAME): glName, of type PFNGLNAMEPROC.
#define MDF_GL_FUNCTIONS(X)                           \
  X(GetString, GETSTRING)                             \
  X(GetIntegerv, GETINTEGERV)                         \
  X(GetError, GETERROR)                               \
  X(Enable, ENABLE)                                   \
  X(Disable, DISABLE)                                 \
  X(Viewport, VIEWPORT)                               \
  X(ClearColor, CLEARCOLOR)                           \
  X(ClearDepth, CLEARDEPTH)                           \
  X(Clear, CLEAR)                                     \
  X(ClearBufferfv, CLEARBUFFERFV)                     \
  X(Finish, FINISH)                                   \
  X(DepthFunc, DEPTHFUNC)                             \
  X(CullFace, CULLFACE)                               \
  X(GenBuffers, GENBUFFERS)                           \
  X(DeleteBuffers, DELETEBUFFERS)                     \
  X(BindBuffer, BINDBUFFER)                           \
  X(BufferData, BUFFERDATA)                           \
  X(GenVertexArrays, GENVERTEXARRAYS)                 \
  X(DeleteVertexArrays, DELETEVERTEXARRAYS)           \
  X(BindVertexArray, BINDVERTEXARRAY)                 \
  X(EnableVertexAttribArray, ENABLEVERTEXATTRIBARRAY) \
  X(VertexAttribPointer, VERTEXATTRIBPOINTER)         \
  X(DrawElements, DRAWELEMENTS)                       \
  X(DrawArrays, DRAWARRAYS)                           \
  X(CreateShader, CREATESHADER)                       \
  X(ShaderSource, SHADERSOURCE)                       \
  X(CompileShader, COMPILESHADER)                     \
  X(GetShaderiv, GETSHADERIV)                         \
  X(GetShaderInfoLog, GETSHADERINFOLOG)               \
  X(DeleteShader, DELETESHADER)                       \
  X(CreateProgram, CREATEPROGRAM)                     \
  X(AttachShader, ATTACHSHADER)                       \
  X(LinkProgram, LINKPROGRAM)                         \
  X(GetProgramiv, GETPROGRAMIV)                       \
  X(GetProgramInfoLog, GETPROGRAMINFOLOG)             \
  X(DeleteProgram, DELETEPROGRAM)                     \
  X(UseProgram, USEPROGRAM)                           \
  X(GetUniformLocation, GETUNIFORMLOCATION)           \
  X(Uniform1i, UNIFORM1I)                             \
  X(Uniform1f, UNIFORM1F)                             \
  X(Uniform2f, UNIFORM2F)                             \
  X(Uniform3f, UNIFORM3F)                             \
  X(Uniform3fv, UNIFORM3FV)                           \
  X(Uniform4fv, UNIFORM4FV)                           \
  X(UniformMatrix3fv, UNIFORMMATRIX3FV)               \
  X(UniformMatrix4fv, UNIFORMMATRIX4FV)               \
  X(GenTextures, GENTEXTURES)                         \
  X(DeleteTextures, DELETETEXTURES)                   \
  X(BindTexture, BINDTEXTURE)                         \
  X(ActiveTexture, ACTIVETEXTURE)                     \
  X(TexImage2D, TEXIMAGE2D)                           \
  X(TexParameteri, TEXPARAMETERI)                     \
  X(GenerateMipmap, GENERATEMIPMAP)                   \
  X(PixelStorei, PIXELSTOREI)                         \
  X(GenFramebuffers, GENFRAMEBUFFERS)                 \
  X(DeleteFramebuffers, DELETEFRAMEBUFFERS)           \
  X(BindFramebuffer, BINDFRAMEBUFFER)                 \
  X(FramebufferTexture2D, FRAMEBUFFERTEXTURE2D)       \
  X(FramebufferRenderbuffer, FRAMEBUFFERRENDERBUFFER) \
  X(CheckFramebufferStatus, CHECKFRAMEBUFFERSTATUS)   \
  X(GenRenderbuffers, GENRENDERBUFFERS)               \
  X(DeleteRenderbuffers, DELETERENDERBUFFERS)         \
  X(BindRenderbuffer, BINDRENDERBUFFER)               \
  X(RenderbufferStorage, RENDERBUFFERSTORAGE)         \
  X(DrawBuffers, DRAWBUFFERS)                         \
  X(ReadBuffer, READBUFFER)                           \
  X(ReadPixels, READPIXELS)                           \
  X(GenQueries, GENQUERIES)                           \
  X(DeleteQueries, DELETEQUERIES)                     \
  X(BeginQuery, BEGINQUERY)                           \
  X(EndQuery, ENDQUERY)                               \
  X(GetQueryObjectui64v, GETQUERYOBJECTUI64V)

struct GlApi {
#define MDF_GL_MEMBER(name, NAME) PFNGL##NAME##PROC name = nullptr;
  MDF_GL_FUNCTIONS(MDF_GL_MEMBER)
#undef MDF_GL_MEMBER
};

// Fills every entry through getProc (called with "glClear", ...). Throws
// std::runtime_error naming the first entry point the backend does not provide.
void loadGlApi(GlApi& api, const std::function<void*(const char*)>& getProc,
               const char* backendName);

}  // namespace render
