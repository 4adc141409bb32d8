// envmap bench — placeholder until issue #4 lands; it refuses with exit code 5.
#include "cli.h"

namespace envmap::cli {

int cmdBench(const std::vector<std::string>&) {
    throw Error(Error::Kind::Unsupported, "'envmap bench' is not implemented in this version");
}

}  // namespace envmap::cli
