#include "envmap/features.h"

#include <OpenImageIO/oiioversion.h>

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
    f.oiioVersion = OIIO_VERSION_STRING;
    return f;
}

}  // namespace envmap
