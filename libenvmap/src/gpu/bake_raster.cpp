// The raster baker (six 90-degree cameras through the EGL context). Not written yet.
#include "bake/bakers.h"

#include "envmap/error.h"

namespace envmap::baking {

EnvMap bakeRaster(const BakeJob&) {
    throw Error(Error::Kind::Unsupported, "--method raster is not implemented yet; use --method embree");
}

bool rasterAvailable(std::string* why) {
    if (why) *why = "the raster baker is not implemented yet";
    return false;
}

}  // namespace envmap::baking
