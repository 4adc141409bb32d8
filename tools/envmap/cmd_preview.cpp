// envmap preview — placeholder until issue #8 lands; it refuses with exit code 5.
#include "cli.h"

namespace envmap::cli {

int cmdPreview(const std::vector<std::string>&) {
    throw Error(Error::Kind::Unsupported, "'envmap preview' is not implemented in this version");
}

}  // namespace envmap::cli
