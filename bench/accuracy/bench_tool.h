// envmap-bench: the benchmarks and verification reports of libenvmap, apart from the shipped
// `envmap` tool. A table of subcommands (main.cpp), each in cmd_<name>.cpp; the argument
// parsing, exit codes and JSON output are the CLI's (tools/envmap/cli.h).
#pragma once

#include <string>
#include <vector>

namespace envmap::bench {

// Entry points.
int cmdAccuracy(const std::vector<std::string>& args);         // cmd_accuracy.cpp
int cmdBudget(const std::vector<std::string>& args);           // cmd_budget.cpp
int cmdIbl(const std::vector<std::string>& args);              // cmd_ibl.cpp
int cmdSolidAngle(const std::vector<std::string>& args);       // cmd_solid_angle.cpp
int cmdStabilityReport(const std::vector<std::string>& args);  // cmd_stability_report.cpp

// Comma-separated integers (cli::splitList's items): Error(Usage) naming `option` for an item
// that is not one.
std::vector<int> intList(const std::string& s, const char* option);

}  // namespace envmap::bench
