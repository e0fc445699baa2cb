// The driver of a fuzz target built without libFuzzer (any compiler): runs every input of the
// given files and folders once, then `--mutations N` variants of each, made by a seeded mutator,
// so a run is the same on every machine and every time (CI replays the corpus this way; the
// open-ended search is libFuzzer's, scripts/fuzz.sh).
//
//   fuzz_NAME [--mutations N] [--seed S] [--mutation I --save FILE] PATH...
//
// A crash or an abort names the input and the mutation, and how to write it out as a file.
#include <algorithm>
#include <array>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) __attribute__((weak));

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxLength = 1 << 16;

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() { return s_ = splitmix(s_); }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t s_;
};

// Values that sit on the edges parsers get wrong: zero, signs, the ends of integer ranges, NaN
// and infinities as IEEE bit patterns.
void put_interesting(std::vector<std::uint8_t>& b, Rng& r) {
  if (b.empty()) return;
  static constexpr std::array<std::uint64_t, 12> k64 = {
      0,
      1,
      0xFFFFFFFFFFFFFFFFULL,
      0x7FFFFFFFFFFFFFFFULL,
      0x8000000000000000ULL,
      0x7FF8000000000000ULL,  // double NaN
      0x7FF0000000000000ULL,  // +inf
      0xFFF0000000000000ULL,  // -inf
      0x000000007FFFFFFFULL,
      0x0000000080000000ULL,
      0x00000000FFFFFFFFULL,
      0x7FC00000ULL,  // float NaN
  };
  static constexpr std::array<std::uint8_t, 6> k8 = {0, 1, 0x7F, 0x80, 0xFF, 0x10};
  static constexpr std::array<std::uint16_t, 5> k16 = {0, 0x7FFF, 0x8000, 0xFFFF, 0x0100};
  const std::size_t width = std::size_t{1} << r.below(4);  // 1, 2, 4 or 8 bytes
  if (b.size() < width) return;
  const std::size_t at = r.below(b.size() - width + 1);
  std::uint64_t v = 0;
  if (width == 1) v = k8[r.below(k8.size())];
  if (width == 2) v = k16[r.below(k16.size())];
  if (width >= 4) v = k64[r.below(k64.size())];
  const bool big = r.below(2) == 0;
  for (std::size_t i = 0; i < width; ++i) {
    const std::size_t shift = 8 * (big ? width - 1 - i : i);
    b[at + i] = static_cast<std::uint8_t>((v >> shift) & 0xFF);
  }
}

void mutate_once(std::vector<std::uint8_t>& b, Rng& r) {
  switch (r.below(10)) {
    case 0:  // flip a bit
      if (!b.empty()) b[r.below(b.size())] ^= static_cast<std::uint8_t>(1u << r.below(8));
      break;
    case 1:  // a random byte
      if (!b.empty()) b[r.below(b.size())] = static_cast<std::uint8_t>(r.next());
      break;
    case 2:
      put_interesting(b, r);
      break;
    case 3:  // insert bytes
      if (b.size() < kMaxLength) {
        const std::size_t n = 1 + r.below(8);
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(r.below(b.size() + 1)), n,
                 static_cast<std::uint8_t>(r.next()));
      }
      break;
    case 4:  // erase a range
      if (!b.empty()) {
        const std::size_t at = r.below(b.size());
        const std::size_t n = 1 + r.below(std::min<std::size_t>(16, b.size() - at));
        b.erase(b.begin() + static_cast<std::ptrdiff_t>(at),
                b.begin() + static_cast<std::ptrdiff_t>(at + n));
      }
      break;
    case 5:  // duplicate a range
      if (!b.empty() && b.size() < kMaxLength) {
        const std::size_t at = r.below(b.size());
        const std::size_t n = 1 + r.below(std::min<std::size_t>(64, b.size() - at));
        std::vector<std::uint8_t> chunk(b.begin() + static_cast<std::ptrdiff_t>(at),
                                        b.begin() + static_cast<std::ptrdiff_t>(at + n));
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(r.below(b.size() + 1)), chunk.begin(),
                 chunk.end());
      }
      break;
    case 6:  // swap two bytes
      if (b.size() > 1) std::swap(b[r.below(b.size())], b[r.below(b.size())]);
      break;
    case 7:  // truncate
      if (!b.empty()) b.resize(r.below(b.size()));
      break;
    case 8:  // copy a range over another
      if (b.size() > 1) {
        const std::size_t from = r.below(b.size()), to = r.below(b.size());
        const std::size_t n = 1 + r.below(std::min<std::size_t>(64, b.size() - std::max(from, to)));
        std::memmove(b.data() + to, b.data() + from, n);
      }
      break;
    default:  // a printable character (text formats)
      if (!b.empty()) {
        static constexpr char kText[] = "0123456789-.:,[]{}\"' \n\t#&*!|>%@`eE+x";
        b[r.below(b.size())] = static_cast<std::uint8_t>(kText[r.below(sizeof kText - 1)]);
      }
      break;
  }
  if (b.size() > kMaxLength) b.resize(kMaxLength);
}

// Variant `index` of an input depends on the seed, the input's bytes and the index alone, so it
// is the same whatever other files a run is given.
std::vector<std::uint8_t> mutated(const std::vector<std::uint8_t>& in, std::uint64_t seed,
                                  std::size_t index) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a of the input
  for (const std::uint8_t c : in) h = (h ^ c) * 0x100000001b3ULL;
  Rng r(splitmix(seed ^ splitmix(h + index)));
  std::vector<std::uint8_t> b = in;
  const std::size_t ops = 1 + r.below(4);
  for (std::size_t i = 0; i < ops; ++i) mutate_once(b, r);
  return b;
}

std::vector<std::uint8_t> read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz replay: cannot read %s\n", p.c_str());
    std::exit(2);
  }
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// What is running, for the crash handler (no allocation there).
char g_current[1024] = "";

void on_crash(int sig) {
  const char* what = sig == SIGABRT ? "abort" : sig == SIGSEGV ? "segmentation fault" : "signal";
  std::fprintf(stderr, "fuzz replay: %s while running %s\n", what, g_current);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void run(const std::vector<std::uint8_t>& b) { LLVMFuzzerTestOneInput(b.data(), b.size()); }

int usage() {
  std::fprintf(stderr,
               "usage: fuzz_NAME [--mutations N] [--seed S] [--mutation I --save FILE] PATH...\n"
               "  runs every input file (folders: their files, in name order) once, then N\n"
               "  seeded variants of each; --mutation I --save FILE writes variant I of the one\n"
               "  input given to FILE (to keep a failing variant as a regression input)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  std::size_t mutations = 0;
  std::uint64_t seed = 1;
  long only = -1;
  std::string save;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "fuzz replay: %s needs a value\n", a.c_str());
        std::exit(usage());
      }
      return argv[++i];
    };
    try {
      if (a == "--mutations") {
        mutations = std::stoul(value());
      } else if (a == "--seed") {
        seed = std::stoull(value());
      } else if (a == "--mutation") {
        only = std::stol(value());
      } else if (a == "--save") {
        save = value();
      } else if (a.rfind("--", 0) == 0) {
        std::fprintf(stderr, "fuzz replay: unknown option %s\n", a.c_str());
        return usage();
      } else if (fs::is_directory(a)) {
        std::vector<fs::path> in;
        for (const auto& e : fs::directory_iterator(a))
          if (e.is_regular_file()) in.push_back(e.path());
        std::sort(in.begin(), in.end());
        files.insert(files.end(), in.begin(), in.end());
      } else if (fs::is_regular_file(a)) {
        files.emplace_back(a);
      } else {
        std::fprintf(stderr, "fuzz replay: %s is neither a file nor a folder\n", a.c_str());
        return 2;
      }
    } catch (const std::exception&) {
      std::fprintf(stderr, "fuzz replay: %s: not a number\n", a.c_str());
      return usage();
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "fuzz replay: no input files\n");
    return usage();
  }
  std::signal(SIGABRT, on_crash);
  std::signal(SIGSEGV, on_crash);
  std::signal(SIGFPE, on_crash);
  std::signal(SIGBUS, on_crash);

  std::vector<std::vector<std::uint8_t>> inputs;
  for (const auto& f : files) inputs.push_back(read_file(f));
  if (only >= 0) {
    if (inputs.size() != 1 || save.empty()) {
      std::fprintf(stderr, "fuzz replay: --mutation takes one input file and --save FILE\n");
      return 2;
    }
    const auto b = mutated(inputs[0], seed, static_cast<std::size_t>(only));
    std::ofstream(save, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    std::printf("fuzz replay: wrote variant %ld of %s (%zu bytes) to %s\n", only, files[0].c_str(),
                b.size(), save.c_str());
    return 0;
  }
  std::size_t runs = 0;
  for (std::size_t f = 0; f < inputs.size(); ++f) {
    std::snprintf(g_current, sizeof g_current, "%s", files[f].c_str());
    run(inputs[f]);
    ++runs;
    for (std::size_t m = 0; m < mutations; ++m) {
      std::snprintf(g_current, sizeof g_current,
                    "%s, variant %zu (write it out: %s --seed %llu --mutation %zu --save FILE %s)",
                    files[f].c_str(), m, argv[0], static_cast<unsigned long long>(seed), m,
                    files[f].c_str());
      run(mutated(inputs[f], seed, m));
      ++runs;
    }
  }
  std::printf("fuzz replay: %zu runs (%zu inputs, %zu variants each, seed %llu), no failure\n",
              runs, inputs.size(), mutations, static_cast<unsigned long long>(seed));
  return 0;
}
