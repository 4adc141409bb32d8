#include "envmap/features.h"

#include "oiio/api.h"

namespace envmap {

BuildFeatures buildFeatures() {
    BuildFeatures f;
#ifdef ENVMAP_HAS_OCIO
    f.ocio = true;
#endif
#ifdef ENVMAP_HAS_GL
    f.gl = true;
#endif
#ifdef ENVMAP_HAS_EMBREE
    f.embree = true;
#endif
    f.version = ENVMAP_VERSION;
    // Asking loads the OpenImageIO module (src/oiio/api.h).
    std::string why;
    const oiio::Api* m = oiio::tryModule(&why);
    f.oiioVersion = m ? m->version() : "not loaded: " + why;
    return f;
}

}  // namespace envmap
