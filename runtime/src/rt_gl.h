/* rt_gl.h: the GL function table (every OpenGL 4.5 core entry point burnish
 * uses), filled from a context's get-proc-address, never linked directly.
 *
 * Why a table: libOSMesa.so.8 exports every gl* symbol itself, and so does
 * libGL; a binary that links both binds a direct call to whichever comes
 * first (docs/ecosystem.md §5.1). Here GL_GLEXT_PROTOTYPES stays
 * undefined, so <GL/glcorearb.h> declares only the PFN... types: a direct
 * call such as glClear() is an implicit declaration, an error under -Werror.
 *
 * Use:
 *   const bn_gl *gl = bn_rt_gl(ctx);
 *   gl->ClearColor(0, 0, 0, 1);
 *   gl->Clear(GL_COLOR_BUFFER_BIT);
 *
 * Adding an entry point: add one X(PFNGL..PROC, Name) line to RT_GL_FUNCS
 * below; the struct member, the loader and the missing-entry report follow.
 * The table holds the pointers of the context it was loaded from; a pointer
 * is valid while that context (or one sharing its dispatch) is current.
 */
#ifndef RT_GL_H
#define RT_GL_H

#undef GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include "bn/bn_error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* X(type, name): name is the entry point without its "gl" prefix. */
#define RT_GL_FUNCS(X)                                                              \
    /* state, queries */                                                            \
    X(PFNGLGETERRORPROC, GetError)                                                  \
    X(PFNGLGETSTRINGPROC, GetString)                                                \
    X(PFNGLGETSTRINGIPROC, GetStringi)                                              \
    X(PFNGLGETINTEGERVPROC, GetIntegerv)                                            \
    X(PFNGLGETFLOATVPROC, GetFloatv)                                                \
    X(PFNGLENABLEPROC, Enable)                                                      \
    X(PFNGLDISABLEPROC, Disable)                                                    \
    X(PFNGLISENABLEDPROC, IsEnabled)                                                \
    X(PFNGLVIEWPORTPROC, Viewport)                                                  \
    X(PFNGLSCISSORPROC, Scissor)                                                    \
    X(PFNGLCLEARPROC, Clear)                                                        \
    X(PFNGLCLEARCOLORPROC, ClearColor)                                              \
    X(PFNGLCLEARDEPTHPROC, ClearDepth)                                              \
    X(PFNGLCLEARBUFFERFVPROC, ClearBufferfv)                                        \
    X(PFNGLCOLORMASKPROC, ColorMask)                                                \
    X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                \
    X(PFNGLDEPTHMASKPROC, DepthMask)                                                \
    X(PFNGLCULLFACEPROC, CullFace)                                                  \
    X(PFNGLFRONTFACEPROC, FrontFace)                                                \
    X(PFNGLBLENDFUNCPROC, BlendFunc)                                                \
    X(PFNGLBLENDEQUATIONPROC, BlendEquation)                                        \
    X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                        \
    X(PFNGLPIXELSTOREIPROC, PixelStorei)                                            \
    X(PFNGLREADPIXELSPROC, ReadPixels)                                              \
    X(PFNGLREADBUFFERPROC, ReadBuffer)                                              \
    X(PFNGLFINISHPROC, Finish)                                                      \
    X(PFNGLFLUSHPROC, Flush)                                                        \
    /* buffers */                                                                   \
    X(PFNGLGENBUFFERSPROC, GenBuffers)                                              \
    X(PFNGLCREATEBUFFERSPROC, CreateBuffers)                                        \
    X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                        \
    X(PFNGLBINDBUFFERPROC, BindBuffer)                                              \
    X(PFNGLBINDBUFFERBASEPROC, BindBufferBase)                                      \
    X(PFNGLBINDBUFFERRANGEPROC, BindBufferRange)                                    \
    X(PFNGLBUFFERDATAPROC, BufferData)                                              \
    X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                        \
    X(PFNGLNAMEDBUFFERSTORAGEPROC, NamedBufferStorage)                              \
    X(PFNGLNAMEDBUFFERSUBDATAPROC, NamedBufferSubData)                              \
    X(PFNGLMAPBUFFERRANGEPROC, MapBufferRange)                                      \
    X(PFNGLUNMAPBUFFERPROC, UnmapBuffer)                                            \
    X(PFNGLGETNAMEDBUFFERSUBDATAPROC, GetNamedBufferSubData)                        \
    X(PFNGLCLEARNAMEDBUFFERDATAPROC, ClearNamedBufferData)                          \
    X(PFNGLMEMORYBARRIERPROC, MemoryBarrier)                                        \
    /* vertex arrays, draws */                                                      \
    X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                    \
    X(PFNGLCREATEVERTEXARRAYSPROC, CreateVertexArrays)                              \
    X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                              \
    X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                    \
    X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                    \
    X(PFNGLDISABLEVERTEXATTRIBARRAYPROC, DisableVertexAttribArray)                  \
    X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                            \
    X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)                          \
    X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor)                            \
    X(PFNGLDRAWARRAYSPROC, DrawArrays)                                              \
    X(PFNGLDRAWELEMENTSPROC, DrawElements)                                          \
    X(PFNGLDRAWARRAYSINSTANCEDPROC, DrawArraysInstanced)                            \
    X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)                        \
    X(PFNGLDRAWELEMENTSBASEVERTEXPROC, DrawElementsBaseVertex)                      \
    /* textures, samplers */                                                        \
    X(PFNGLGENTEXTURESPROC, GenTextures)                                            \
    X(PFNGLCREATETEXTURESPROC, CreateTextures)                                      \
    X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                      \
    X(PFNGLBINDTEXTUREPROC, BindTexture)                                            \
    X(PFNGLBINDTEXTUREUNITPROC, BindTextureUnit)                                    \
    X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                        \
    X(PFNGLTEXIMAGE1DPROC, TexImage1D)                                              \
    X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                              \
    X(PFNGLTEXIMAGE3DPROC, TexImage3D)                                              \
    X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                        \
    X(PFNGLTEXSTORAGE2DPROC, TexStorage2D)                                          \
    X(PFNGLTEXSTORAGE3DPROC, TexStorage3D)                                          \
    X(PFNGLTEXTURESTORAGE1DPROC, TextureStorage1D)                                  \
    X(PFNGLTEXTURESTORAGE2DPROC, TextureStorage2D)                                  \
    X(PFNGLTEXTURESTORAGE3DPROC, TextureStorage3D)                                  \
    X(PFNGLTEXTURESUBIMAGE1DPROC, TextureSubImage1D)                                \
    X(PFNGLTEXTURESUBIMAGE2DPROC, TextureSubImage2D)                                \
    X(PFNGLTEXTURESUBIMAGE3DPROC, TextureSubImage3D)                                \
    X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                        \
    X(PFNGLTEXPARAMETERFPROC, TexParameterf)                                        \
    X(PFNGLTEXTUREPARAMETERIPROC, TextureParameteri)                                \
    X(PFNGLTEXTUREPARAMETERFPROC, TextureParameterf)                                \
    X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                                      \
    X(PFNGLGENERATETEXTUREMIPMAPPROC, GenerateTextureMipmap)                        \
    X(PFNGLGETTEXTUREIMAGEPROC, GetTextureImage)                                    \
    X(PFNGLTEXTUREVIEWPROC, TextureView)                                            \
    X(PFNGLCREATESAMPLERSPROC, CreateSamplers)                                      \
    X(PFNGLDELETESAMPLERSPROC, DeleteSamplers)                                      \
    X(PFNGLBINDSAMPLERPROC, BindSampler)                                            \
    X(PFNGLSAMPLERPARAMETERIPROC, SamplerParameteri)                                \
    X(PFNGLSAMPLERPARAMETERFPROC, SamplerParameterf)                                \
    /* framebuffers, renderbuffers */                                               \
    X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                    \
    X(PFNGLCREATEFRAMEBUFFERSPROC, CreateFramebuffers)                              \
    X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                              \
    X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                    \
    X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                          \
    X(PFNGLNAMEDFRAMEBUFFERTEXTUREPROC, NamedFramebufferTexture)                    \
    X(PFNGLNAMEDFRAMEBUFFERTEXTURELAYERPROC, NamedFramebufferTextureLayer)          \
    X(PFNGLNAMEDFRAMEBUFFERRENDERBUFFERPROC, NamedFramebufferRenderbuffer)          \
    X(PFNGLNAMEDFRAMEBUFFERDRAWBUFFERSPROC, NamedFramebufferDrawBuffers)            \
    X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                      \
    X(PFNGLCHECKNAMEDFRAMEBUFFERSTATUSPROC, CheckNamedFramebufferStatus)            \
    X(PFNGLDRAWBUFFERSPROC, DrawBuffers)                                            \
    X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                    \
    X(PFNGLCREATERENDERBUFFERSPROC, CreateRenderbuffers)                            \
    X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                            \
    X(PFNGLNAMEDRENDERBUFFERSTORAGEPROC, NamedRenderbufferStorage)                  \
    /* shaders, programs, uniforms */                                               \
    X(PFNGLCREATESHADERPROC, CreateShader)                                          \
    X(PFNGLDELETESHADERPROC, DeleteShader)                                          \
    X(PFNGLSHADERSOURCEPROC, ShaderSource)                                          \
    X(PFNGLCOMPILESHADERPROC, CompileShader)                                        \
    X(PFNGLGETSHADERIVPROC, GetShaderiv)                                            \
    X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                  \
    X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                        \
    X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                        \
    X(PFNGLATTACHSHADERPROC, AttachShader)                                          \
    X(PFNGLDETACHSHADERPROC, DetachShader)                                          \
    X(PFNGLLINKPROGRAMPROC, LinkProgram)                                            \
    X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                          \
    X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                \
    X(PFNGLUSEPROGRAMPROC, UseProgram)                                              \
    X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                              \
    X(PFNGLGETUNIFORMBLOCKINDEXPROC, GetUniformBlockIndex)                          \
    X(PFNGLUNIFORMBLOCKBINDINGPROC, UniformBlockBinding)                            \
    X(PFNGLUNIFORM1IPROC, Uniform1i)                                                \
    X(PFNGLUNIFORM1FPROC, Uniform1f)                                                \
    X(PFNGLUNIFORM2FPROC, Uniform2f)                                                \
    X(PFNGLUNIFORM3FPROC, Uniform3f)                                                \
    X(PFNGLUNIFORM4FPROC, Uniform4f)                                                \
    X(PFNGLUNIFORM2IPROC, Uniform2i)                                                \
    X(PFNGLUNIFORM1IVPROC, Uniform1iv)                                              \
    X(PFNGLUNIFORM1FVPROC, Uniform1fv)                                              \
    X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                              \
    X(PFNGLUNIFORM4FVPROC, Uniform4fv)                                              \
    X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                                  \
    X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                  \
    /* debug output (KHR_debug, core in 4.3), labels */                             \
    X(PFNGLDEBUGMESSAGECALLBACKPROC, DebugMessageCallback)                          \
    X(PFNGLDEBUGMESSAGECONTROLPROC, DebugMessageControl)                            \
    X(PFNGLOBJECTLABELPROC, ObjectLabel)                                            \
    X(PFNGLPUSHDEBUGGROUPPROC, PushDebugGroup)                                      \
    X(PFNGLPOPDEBUGGROUPPROC, PopDebugGroup)                                        \
    /* timer queries, sync */                                                       \
    X(PFNGLGENQUERIESPROC, GenQueries)                                              \
    X(PFNGLDELETEQUERIESPROC, DeleteQueries)                                        \
    X(PFNGLQUERYCOUNTERPROC, QueryCounter)                                          \
    X(PFNGLBEGINQUERYPROC, BeginQuery)                                              \
    X(PFNGLENDQUERYPROC, EndQuery)                                                  \
    X(PFNGLGETQUERYOBJECTUI64VPROC, GetQueryObjectui64v)                            \
    X(PFNGLFENCESYNCPROC, FenceSync)                                                \
    X(PFNGLCLIENTWAITSYNCPROC, ClientWaitSync)                                      \
    X(PFNGLDELETESYNCPROC, DeleteSync)

typedef struct bn_gl {
#define RT_GL_MEMBER(type, name) type name;
    RT_GL_FUNCS(RT_GL_MEMBER)
#undef RT_GL_MEMBER
    /* Filled by rt_gl_load from the context itself. */
    int major, minor; /* GL_MAJOR_VERSION / GL_MINOR_VERSION */
    int core;         /* GL_CONTEXT_CORE_PROFILE_BIT set */
    char renderer[128], version[128];
} bn_gl;

/* A generic function pointer: what OSMesaGetProcAddress / glfwGetProcAddress return. */
typedef void (*rt_gl_proc)(void);
typedef rt_gl_proc (*rt_gl_get_proc_fn)(void *user, const char *name);

/* Fill *gl from get_proc (the context must be current). Every entry of
 * RT_GL_FUNCS is required: the first one get_proc returns NULL for is named
 * in the error (BN_ERR_UNSUPPORTED), and *gl is zeroed. Then checks that the
 * context is OpenGL >= 4.5 core (BN_ERR_UNSUPPORTED otherwise). `what` names
 * the backend in messages ("osmesa", "glfw").
 * Note: Mesa's and GLX's get-proc-address hand out a dispatch stub for any
 * "gl..." name, also for functions the driver lacks; the version check is the
 * guard that catches those. */
bn_result rt_gl_load(bn_gl *gl, rt_gl_get_proc_fn get_proc, void *user, const char *what, bn_error *err);

/* Number of entries in RT_GL_FUNCS, and the name of entry i ("glClear"). */
int rt_gl_entry_count(void);
const char *rt_gl_entry_name(int i);

/* Short name of a GL error or framebuffer status enum ("GL_INVALID_ENUM"). */
const char *rt_gl_enum_name(GLenum e);

/* Drain glGetError; when there was one, record "<what>: GL_INVALID_..." in
 * err and return BN_ERR_INTERNAL (a GL error is a bug of ours, not input). */
bn_result rt_gl_check(const bn_gl *gl, const char *what, bn_error *err);

#ifdef __cplusplus
}
#endif
#endif
