// envmap analyze — placeholder until issue #3 lands; it refuses with exit code 5.
#include "cli.h"

namespace envmap::cli {

int cmdAnalyze(const std::vector<std::string>&) {
    throw Error(Error::Kind::Unsupported, "'envmap analyze' is not implemented in this version");
}

}  // namespace envmap::cli
