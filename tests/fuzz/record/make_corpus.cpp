// Writes the seed corpus for fuzz_mcap_reader with our own writer (run once; the output
// is committed): complete files in each compression, and cut-short copies that send the
// reader down the scan path. Usage: record_fuzz_make_corpus <corpus dir>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "teleop/record/mcap_writer.hpp"

using namespace teleop::record;

namespace {

bool write_seed(const std::filesystem::path& dir, const std::string& name, Compression c, std::uint32_t messages) {
  const auto path = dir / (name + ".mcap");
  WriterOptions opt;
  opt.compression = c;
  opt.chunk_size_bytes = 160;
  McapWriter w;
  if (!w.open(path.string(), opt).ok) return false;
  const auto schema = w.add_schema("teleop::msg::State", std::string("module teleop { struct State { double q; }; };"));
  const auto a = w.add_channel("/leader/state", schema.value, {{"qos", "reliable"}});
  const auto b = w.add_channel("/raw", 0, {}, "json");
  for (std::uint32_t i = 0; i < messages; ++i) {
    const std::vector<std::uint8_t> payload(4 + i % 9, static_cast<std::uint8_t>(i));
    // Stamps out of order now and then, so the merge has work to do.
    if (!w.write(i % 3 ? a.value : b.value, i, 1000 + (i % 5 == 4 ? i - 3 : i), 1000 + i, payload).ok) return false;
  }
  if (!w.close().ok) return false;
  // The same file without its last 40 bytes: no footer, so the scan is taken.
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream cut(dir / (name + "_cut.mcap"), std::ios::binary);
  cut.write(bytes.data(), static_cast<std::streamsize>(bytes.size() > 40 ? bytes.size() - 40 : 0));
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus dir>\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir(argv[1]);
  std::filesystem::create_directories(dir);
  const bool ok = write_seed(dir, "none", Compression::kNone, 12) && write_seed(dir, "zstd", Compression::kZstd, 12) &&
                  write_seed(dir, "lz4", Compression::kLz4, 12) && write_seed(dir, "empty", Compression::kNone, 0);
  return ok ? 0 : 1;
}
