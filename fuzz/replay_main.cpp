// Without libFuzzer (the normal gcc build): runs a target once on every file given, or every
// file in the folders given. ctest replays the seed corpora and every crash found so far.
// `--valid DIR`: every file in DIR must also be read without an error (the seeds are valid
// inputs, so that fuzzing starts from the readers' real paths).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::vector<std::filesystem::path> filesIn(const std::string& arg) {
    namespace fs = std::filesystem;
    std::vector<fs::path> files;
    if (!fs::is_directory(arg)) return {arg};
    for (const auto& e : fs::recursive_directory_iterator(arg))
        if (e.is_regular_file() && e.path().filename() != "README") files.push_back(e.path());
    return files;
}

void replay(const std::filesystem::path& f) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
    std::size_t replayed = 0;
    for (int i = 1; i < argc; ++i) {
        const bool must_read = std::string(argv[i]) == "--valid" && i + 1 < argc;
        if (must_read) ++i;
        for (const auto& f : filesIn(argv[i])) {
            const int before = ndtslam::fuzz::acceptedInputs();
            replay(f);
            ++replayed;
            if (must_read && ndtslam::fuzz::acceptedInputs() == before) {
                std::fprintf(stderr, "%s: a seed the reader does not take\n", f.c_str());
                return 1;
            }
        }
    }
    std::printf("replayed %zu inputs\n", replayed);
    return 0;
}
