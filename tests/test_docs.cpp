// docs/ says what the program does: the generated pages are up to date, every output column
// is documented and every documented column exists, and lines stay readable.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "ndtslam/io/reliability_csv.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {

std::string sourcePath(const std::string& relative) { return dataPath("../../" + relative); }

// The first column of each table row of `section` ("`name` | ..." rows) in a markdown page.
std::set<std::string> tableNames(const std::string& page, const std::string& section) {
    std::set<std::string> names;
    std::istringstream in(page.substr(page.find(section)));
    std::string line;
    bool in_table = false;
    std::smatch m;
    static const std::regex row("^\\| `([A-Za-z0-9_]+)`(, `([A-Za-z0-9_]+)`)? \\|");
    while (std::getline(in, line)) {
        if (line.rfind("|", 0) == 0) {
            in_table = true;
            if (std::regex_search(line, m, row)) {
                names.insert(m[1]);
                if (m[3].matched) names.insert(m[3]);
            }
        } else if (in_table) {
            break;
        }
    }
    return names;
}

}  // namespace

TEST(Docs, GeneratedPagesMatchTheProgram) {
    const CommandResult r = runCommand("--version");  // the program exists
    ASSERT_EQ(r.exit_code, 0);
    const int rc = std::system(
        ("sh '" + sourcePath("scripts/docs") + "' --check '" + binaryPath() + "'").c_str());
    EXPECT_EQ(rc, 0) << "run scripts/docs to regenerate docs/cli.md and docs/config.md";
}

TEST(Docs, EveryReliabilityColumnIsDocumentedAndNoOther) {
    const std::string formats = readFile(sourcePath("docs/formats.md"));
    ASSERT_FALSE(formats.empty());
    const std::set<std::string> documented = tableNames(formats, "`reliability.csv`:");
    const std::vector<std::string>& cols = io::reliabilityColumns();
    for (const std::string& c : cols)
        EXPECT_TRUE(documented.count(c)) << c << " is not in docs/formats.md";
    for (const std::string& d : documented)
        EXPECT_NE(std::find(cols.begin(), cols.end(), d), cols.end())
            << d << " is documented but not written";
}

// The other CSV files a run and an evaluation write: every header column is named in formats.md.
TEST(Docs, EveryOutputColumnIsNamed) {
    TempDir d;
    const std::string seq = dataPath("kitti00/seq");
    ASSERT_EQ(
        runCommand("run '" + seq + "' --count 5 --traffic --quiet --out '" + d.file("run") + "'")
            .exit_code,
        0);
    ASSERT_EQ(runCommand("eval --estimate '" + d.file("run/trajectory.tum") + "' --gt '" + seq +
                         "/poses.txt' --out '" + d.file("eval") + "'")
                  .exit_code,
              0);
    const std::string formats = readFile(sourcePath("docs/formats.md"));
    for (const char* f :
         {"run/loops.csv", "run/traffic.csv", "eval/errors.csv", "eval/table.csv"}) {
        std::istringstream in(readFile(d.file(f)));
        std::string header;
        std::getline(in, header);
        ASSERT_FALSE(header.empty()) << f;
        for (const std::string& c : splitCsv(header))
            EXPECT_NE(formats.find("`" + c + "`"), std::string::npos)
                << f << ": " << c << " is not in docs/formats.md";
    }
}

// No line of prose wider than 100 characters: tables, URLs and the program's own help text in
// fenced blocks are exempt.
TEST(Docs, LinesFitOneHundredColumns) {
    for (const char* page : {"README.md", "docs/cli.md", "docs/config.md", "docs/formats.md",
                             "docs/method.md", "docs/development.md", "docs/benchmarks.md", "docs/ros.md"}) {
        std::istringstream in(readFile(sourcePath(page)));
        ASSERT_TRUE(in.good()) << page;
        std::string line;
        bool fenced = false;
        for (int no = 1; std::getline(in, line); ++no) {
            if (line.rfind("```", 0) == 0) fenced = !fenced;
            if (fenced || line.rfind("|", 0) == 0 || line.find("http") != std::string::npos)
                continue;
            EXPECT_LE(line.size(), 100u) << page << ":" << no;
        }
    }
    std::istringstream readme(readFile(sourcePath("README.md")));
    int lines = 0;
    for (std::string l; std::getline(readme, l);) ++lines;
    EXPECT_LE(lines, 160);
}

// The README's and docs' ```sh blocks run as written (from the repository root; here in a
// temporary folder, with the paths into the repository made absolute).
TEST(Docs, ShellBlocksRunAsWritten) {
    TempDir d;
    const std::string root = sourcePath("");
    int commands = 0;
    for (const char* page :
         {"README.md", "docs/formats.md", "docs/method.md", "docs/development.md"}) {
        std::istringstream in(readFile(sourcePath(page)));
        std::string line, command;
        bool block = false;
        while (std::getline(in, line)) {
            if (line.rfind("```", 0) == 0) {
                block = line == "```sh";
                continue;
            }
            if (!block) continue;
            command += line;
            if (!command.empty() && command.back() == '\\') {
                command.pop_back();
                continue;
            }
            if (command.rfind("build/ndtslam ", 0) != 0) {
                command.clear();
                continue;
            }
            std::string args = command.substr(std::string("build/ndtslam ").size());
            const std::string data = root + "/tests/data/";
            for (std::size_t at = args.find("tests/data/"); at != std::string::npos;
                 at = args.find("tests/data/", at + data.size()))
                args.replace(at, 11, data);
            const CommandResult r = runCommand("--version >/dev/null && cd '" + d.path + "' && '" +
                                               binaryPath() + "' " + args);
            EXPECT_EQ(r.exit_code, 0) << page << ": " << command << "\n" << r.err;
            ++commands;
            command.clear();
        }
    }
    EXPECT_GE(commands, 3);
}
