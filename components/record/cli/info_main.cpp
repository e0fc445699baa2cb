// `ascento info FILE`: topics, types, counts, duration and compression of a recording.
#include <iostream>
#include <string>

#include "ascento/framework/cli.hpp"
#include "ascento/mcap/reader.hpp"

namespace {
const char* kSummary = "show what an MCAP recording holds (topics, counts, duration, compression)";

void help() {
  std::cout << "usage: ascento info [--scan] FILE\n"
            << kSummary << ".\n\n"
            << "  --scan    ignore the file's summary and read every record (checks all CRCs)\n"
            << "A damaged or truncated file is still reported up to the damage; the problems\n"
            << "found (byte offset and what) go to stderr and the exit status is 1.\n"
            << "Exit status: 0 intact, 1 damaged or unreadable, 64 usage.\n";
}
}  // namespace

int main(int argc, char** argv) {
  std::string file;
  bool scan = false;
  ascento::cli::Parser cli("ascento info", kSummary, help);
  cli.flag({"--scan"}, [&] { scan = true; }).positional("FILE", [&](const std::string& f) {
    file = f;
  });
  if (const int rc = cli.parse(argc, argv); rc >= 0) return rc;
  try {
    ascento::mcap::ReaderOptions o;
    o.use_summary = !scan;
    const auto reader = ascento::mcap::Reader::open(file, o);
    const ascento::mcap::Info info = reader.info();
    std::cout << "file: " << file << "\n" << ascento::mcap::format_info(info);
    // info() reads through the summary when it can; a damaged chunk only shows once read, so
    // read every message too before declaring the file intact.
    auto it = reader.messages(ascento::mcap::ReadFilter{.order = ascento::mcap::ReadOrder::kFile});
    while (it.next()) {
    }
    if (!reader.problems().empty()) {
      std::cerr << "ascento info: " << file << ": damaged, " << reader.problems().size()
                << " problem(s); everything before the damage was read:\n";
      for (const auto& p : reader.problems()) std::cerr << "  " << to_string(p) << "\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "ascento info: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
