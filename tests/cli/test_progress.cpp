// The progress line: one line that fits the terminal, with the phase, elapsed time and an
// estimate of the time left.
#include "cli.h"
#include "support/cli_run.h"

#include <gtest/gtest.h>

#include <sstream>

using namespace envmap;
using envmap::cli::Progress;

TEST(Progress, LineFitsEveryWidthAndKeepsWhatMattersMost) {
    for (int columns : {12, 20, 40, 80, 200}) {
        const std::string l = Progress::line("converting", 0.5, 12.0, 6.0, columns);
        EXPECT_LE(int(l.size()), columns - 1) << columns << ": " << l;
        if (columns >= 20) {
            EXPECT_NE(l.find(" 50%"), std::string::npos) << l;
        }
    }
    const std::string wide = Progress::line("converting", 0.25, 10.0, 4.0, 80);
    EXPECT_EQ(wide.rfind("converting [", 0), 0u) << wide;
    EXPECT_NE(wide.find(" 10.0s"), std::string::npos) << wide;      // elapsed since the start
    EXPECT_NE(wide.find("ETA 12.0s"), std::string::npos) << wide;   // the phase's rate: 4 s for 25%
    const std::string narrow = Progress::line("converting", 0.25, 10.0, 4.0, 30);
    EXPECT_EQ(narrow.find('['), std::string::npos) << narrow;       // no room for a bar
    EXPECT_EQ(Progress::line("writing", 1.0, 3.0, 1.0, 80).find("ETA"), std::string::npos);
}

TEST(Progress, FortyColumnTerminalGetsOneLineOverwrittenInPlace) {
    test::TempDir dir;
    // script(1) gives the tool a terminal; COLUMNS sets its width.
    const std::string cmd = "COLUMNS=40 " + std::string(ENVMAP_CLI) + " convert " ENVMAP_SOURCE_DIR "/data/forest.exr " +
                            dir / "cube.exr" + " --to cube --size 96 --filter area";
    const std::string out = dir / "typescript";
    ASSERT_EQ(std::system(("script -qec '" + cmd + "' " + out + " > /dev/null 2>&1").c_str()), 0);
    std::string text = test::readText(out);
    // Every progress line (the pieces between carriage returns and newlines that show a
    // percentage) is at most 39 columns wide.
    std::string piece;
    int converting = 0, newlines = 0;
    for (char c : text) {
        if (c == '\r' || c == '\n') {
            if (piece.find('%') != std::string::npos && piece.rfind("Script ", 0) != 0) {
                EXPECT_LE(piece.size(), 39u) << "[" << piece << "]";
                converting += piece.find("converting") != std::string::npos;
            }
            newlines += c == '\n';
            piece.clear();
        } else {
            piece += c;
        }
    }
    EXPECT_GT(converting, 0) << text;
    // The updates overwrite one line: the newlines are script's two, the bar's last and the
    // tool's result line.
    EXPECT_LE(newlines, 6) << text;
}
