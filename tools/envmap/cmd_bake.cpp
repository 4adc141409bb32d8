// envmap bake — placeholder until issue #6 lands; it refuses with exit code 5.
#include "cli.h"

namespace envmap::cli {

int cmdBake(const std::vector<std::string>&) {
    throw Error(Error::Kind::Unsupported, "'envmap bake' is not implemented in this version");
}

}  // namespace envmap::cli
