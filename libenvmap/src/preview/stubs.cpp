// What the preview offers when a back-end is not built: the GPU renderer without GL, the
// CPU's mesh queries without Embree. Both refuse with Error(Unsupported).
#include "preview/preview_internal.h"

#include "envmap/error.h"

namespace envmap::preview {

#ifndef ENVMAP_HAS_GL
std::unique_ptr<FrameRenderer> makeGpuRenderer(Scene&) {
    throw Error(Error::Kind::Unsupported, "preview --device gpu: this build has no OpenGL back-end (use --device cpu)");
}
#endif

#ifndef ENVMAP_HAS_EMBREE
std::unique_ptr<MeshTracer> makeMeshTracer(const Mesh&) {
    throw Error(Error::Kind::Unsupported,
                "preview --device cpu: meshes (teapot, files, displaced objects) need Embree, which this build lacks "
                "(use --device gpu)");
}
bool meshTracerAvailable() { return false; }
#endif

}  // namespace envmap::preview
