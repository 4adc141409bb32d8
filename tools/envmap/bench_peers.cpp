#include "bench_peers.h"

namespace envmap::cli {

// Placeholder until the peer runners land: no peer is run.
std::vector<PeerRun> runPeers(const EnvMap&, Format, int, int) { return {}; }

}  // namespace envmap::cli
