// teleop_record's export (see export.hpp). Columns come from topics.hpp's field lists, so the
// CSV header, the MAT struct and the IDL stay in the same order.
#include "export.hpp"

#include "teleop/record/mcap_reader.hpp"
#include "topics.hpp"

#include <nlohmann/json.hpp>

#ifdef TELEOP_HAVE_MATIO
#include <matio.h>
#endif

#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <type_traits>

namespace teleop::record_tool {

namespace {

namespace tp = transport;

enum class Kind { u8, u32, u64, i64, f64, text };

template <class V>
constexpr Kind kind_of() {
  if constexpr (std::is_same_v<V, std::uint8_t>)
    return Kind::u8;
  else if constexpr (std::is_same_v<V, std::uint32_t>)
    return Kind::u32;
  else if constexpr (std::is_same_v<V, std::uint64_t>)
    return Kind::u64;
  else if constexpr (std::is_same_v<V, std::int64_t>)
    return Kind::i64;
  else if constexpr (std::is_same_v<V, double> || std::is_same_v<V, std::span<const double>>)
    return Kind::f64;
  else
    return Kind::text;
}

std::size_t element_bytes(Kind k) {
  switch (k) {
    case Kind::u8:
      return 1;
    case Kind::u32:
      return 4;
    case Kind::u64:
    case Kind::i64:
    case Kind::f64:
      return 8;
    case Kind::text:
      return 0;
  }
  return 0;
}

// One field over all rows: fixed-size values row-major in `data` (width per row), or text.
struct Column {
  std::string name;
  Kind kind{Kind::f64};
  std::size_t width{1};
  std::vector<unsigned char> data;
  std::vector<std::string> text;
};

struct Table {
  Table() = default;
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;
  ~Table() {
    if (csv != nullptr) std::fclose(csv);
  }
  std::string topic;
  std::string name;
  tp::WireType type{};
  std::vector<Column> columns;  // log_time_ns, publish_time_ns, t_s, then the fields
  std::size_t rows{0};
  std::FILE* csv{nullptr};
  std::string csv_path;
};

template <class T>
void put(Column& c, const T& v) {
  const auto* p = reinterpret_cast<const unsigned char*>(&v);
  c.data.insert(c.data.end(), p, p + sizeof(T));
}

void csv_text(std::FILE* f, std::string_view s) {
  std::fputc('"', f);
  for (char ch : s) {
    if (ch == '"') std::fputc('"', f);
    std::fputc(ch, f);
  }
  std::fputc('"', f);
}

void csv_header(Table& t) {
  bool first = true;
  for (const Column& c : t.columns) {
    for (std::size_t k = 0; k < c.width; ++k) {
      if (!first) std::fputc(',', t.csv);
      first = false;
      if (c.width == 1)
        std::fputs(c.name.c_str(), t.csv);
      else
        std::fprintf(t.csv, "%s_%zu", c.name.c_str(), k);
    }
  }
  std::fputc('\n', t.csv);
}

// The row just appended (the last `width` values of every column) as one CSV line.
void csv_row(Table& t) {
  bool first = true;
  for (const Column& c : t.columns) {
    const std::size_t eb = element_bytes(c.kind);
    for (std::size_t k = 0; k < c.width; ++k) {
      if (!first) std::fputc(',', t.csv);
      first = false;
      if (c.kind == Kind::text) {
        csv_text(t.csv, c.text.back());
        continue;
      }
      const unsigned char* p = c.data.data() + c.data.size() - (c.width - k) * eb;
      switch (c.kind) {
        case Kind::u8:
          std::fprintf(t.csv, "%u", static_cast<unsigned>(*p));
          break;
        case Kind::u32: {
          std::uint32_t v;
          std::memcpy(&v, p, 4);
          std::fprintf(t.csv, "%" PRIu32, v);
          break;
        }
        case Kind::u64: {
          std::uint64_t v;
          std::memcpy(&v, p, 8);
          std::fprintf(t.csv, "%" PRIu64, v);
          break;
        }
        case Kind::i64: {
          std::int64_t v;
          std::memcpy(&v, p, 8);
          std::fprintf(t.csv, "%" PRId64, v);
          break;
        }
        case Kind::f64: {
          double v;
          std::memcpy(&v, p, 8);
          char buf[32];
          const auto r = std::to_chars(buf, buf + sizeof(buf), v);  // shortest text that reads back exactly
          std::fwrite(buf, 1, static_cast<std::size_t>(r.ptr - buf), t.csv);
          break;
        }
        case Kind::text:
          break;
      }
    }
  }
  std::fputc('\n', t.csv);
}

// Appends one decoded message; the first one also defines the columns.
template <class M>
void append(Table& t, std::uint64_t log_ns, std::uint64_t pub_ns, std::uint64_t t0_ns, const M& m) {
  if (t.columns.empty()) {
    t.columns.push_back({"log_time_ns", Kind::u64, 1, {}, {}});
    t.columns.push_back({"publish_time_ns", Kind::u64, 1, {}, {}});
    t.columns.push_back({"t_s", Kind::f64, 1, {}, {}});
    visit_fields(m, [&](const char* name, const auto& v) {
      using V = std::decay_t<decltype(v)>;
      std::size_t width = 1;
      if constexpr (std::is_same_v<V, std::span<const double>>) width = v.size();
      t.columns.push_back({name, kind_of<V>(), width, {}, {}});
    });
  }
  put(t.columns[0], log_ns);
  put(t.columns[1], pub_ns);
  put(t.columns[2], static_cast<double>(static_cast<std::int64_t>(log_ns - t0_ns)) * 1e-9);
  std::size_t i = 3;
  visit_fields(m, [&](const char*, const auto& v) {
    using V = std::decay_t<decltype(v)>;
    Column& c = t.columns[i++];
    if constexpr (std::is_same_v<V, std::span<const double>>) {
      for (double d : v) put(c, d);
    } else if constexpr (std::is_same_v<V, std::string_view>) {
      c.text.emplace_back(v);
    } else {
      put(c, v);
    }
  });
  ++t.rows;
}

#ifdef TELEOP_HAVE_MATIO
std::pair<matio_classes, matio_types> mat_class(Kind k) {
  switch (k) {
    case Kind::u8:
      return {MAT_C_UINT8, MAT_T_UINT8};
    case Kind::u32:
      return {MAT_C_UINT32, MAT_T_UINT32};
    case Kind::u64:
      return {MAT_C_UINT64, MAT_T_UINT64};
    case Kind::i64:
      return {MAT_C_INT64, MAT_T_INT64};
    case Kind::f64:
      return {MAT_C_DOUBLE, MAT_T_DOUBLE};
    case Kind::text:
      return {MAT_C_CELL, MAT_T_CELL};
  }
  return {MAT_C_DOUBLE, MAT_T_DOUBLE};
}

// One column as a MATLAB value: N x width (column-major, so the row-major data is transposed),
// or an N x 1 cell of char rows for text.
matvar_t* mat_column(const Column& c, std::size_t rows) {
  size_t dims[2] = {rows, c.width};
  if (c.kind == Kind::text) {
    matvar_t* cell = Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
    for (std::size_t r = 0; r < rows; ++r) {
      size_t sd[2] = {1, c.text[r].size()};
      Mat_VarSetCell(cell, static_cast<int>(r),
                     Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, sd, const_cast<char*>(c.text[r].data()), 0));
    }
    return cell;
  }
  const std::size_t eb = element_bytes(c.kind);
  std::vector<unsigned char> col(c.data.size());
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t k = 0; k < c.width; ++k)
      std::memcpy(&col[(k * rows + r) * eb], &c.data[(r * c.width + k) * eb], eb);
  const auto [cls, typ] = mat_class(c.kind);
  return Mat_VarCreate(nullptr, cls, typ, 2, dims, col.data(), 0);  // copies
}

bool write_mat(const std::string& path, const std::vector<Table*>& tables, std::string& error) {
  mat_t* mat = Mat_CreateVer(path.c_str(), "teleop_record export", MAT_FT_MAT5);
  if (mat == nullptr) {
    error = path + ": cannot create";
    return false;
  }
  bool ok = true;
  for (const Table* t : tables) {
    std::vector<const char*> names;
    for (const Column& c : t->columns) names.push_back(c.name.c_str());
    names.push_back(nullptr);
    size_t dims[2] = {1, 1};
    matvar_t* st = Mat_VarCreateStruct2(t->name.c_str(), 2, dims, names.data());
    for (const Column& c : t->columns) Mat_VarSetStructFieldByName(st, c.name.c_str(), 0, mat_column(c, t->rows));
    if (Mat_VarWrite(mat, st, MAT_COMPRESSION_ZLIB) != 0) {
      error = path + ": cannot write " + t->name;
      ok = false;
    }
    Mat_VarFree(st);
    if (!ok) break;
  }
  Mat_Close(mat);
  return ok;
}
#endif

}  // namespace

bool mat_export_available() noexcept {
#ifdef TELEOP_HAVE_MATIO
  return true;
#else
  return false;
#endif
}

std::string table_name(const std::string& topic) {
  std::string n;
  for (char c : topic) {
    const bool word = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    n += word ? c : '_';
  }
  while (!n.empty() && n.front() == '_') n.erase(n.begin());
  if (n.empty() || (n.front() >= '0' && n.front() <= '9')) n = "t_" + n;
  if (n.size() > 63) n.resize(63);  // MATLAB's namelengthmax
  return n;
}

std::string export_recording(const std::string& mcap_path, const std::string& out_dir, ExportFormat format,
                             int& exit_code) {
  nlohmann::json j;
  j["teleop_record"] = "export";
  j["format"] = format == ExportFormat::csv ? "csv" : "mat";
  j["input"] = mcap_path;
  auto fail = [&](int code, const std::string& why) {
    exit_code = code;
    j["error"] = why;
    return j.dump();
  };
  if (format == ExportFormat::mat && !mat_export_available())
    return fail(2, "this build has no MATLAB export: libmatio (libmatio-dev, pkg-config 'matio') was not found");

  record::McapReader reader;
  if (auto st = reader.open(mcap_path); !st.ok) return fail(1, st.error);
  j["recovered"] = !reader.report().used_summary;
  if (!reader.report().used_summary)
    std::fprintf(stderr, "teleop_record: %s has no intact summary (%s); exporting the %llu complete chunks\n",
                 mcap_path.c_str(), reader.report().summary_problem.c_str(),
                 static_cast<unsigned long long>(reader.report().chunks));
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return fail(1, out_dir + ": " + ec.message());

  std::map<std::uint16_t, std::unique_ptr<Table>> tables;
  nlohmann::json skipped = nlohmann::json::array();
  for (const auto& [id, ch] : reader.channels()) {
    const auto s = reader.schemas().find(ch.schema_id);
    tp::WireType type{};
    if (s == reader.schemas().end() || ch.message_encoding != "cdr" || !wire_type_of(s->second.name, type)) {
      skipped.push_back(ch.topic);
      continue;
    }
    auto t = std::make_unique<Table>();
    t->topic = ch.topic;
    t->name = table_name(ch.topic);
    t->type = type;
    tables.emplace(id, std::move(t));
  }

  std::uint64_t undecodable = 0;
  std::uint64_t t0 = reader.statistics() ? reader.statistics()->message_start_time : 0;
  bool have_t0 = reader.statistics().has_value() && reader.statistics()->message_count > 0;
  record::MessageCursor cur = reader.messages();
  record::MessageView m;
  while (cur.next(m)) {
    if (!have_t0) {
      t0 = m.log_time_ns;
      have_t0 = true;
    }
    auto it = tables.find(m.channel->id);
    if (it == tables.end()) continue;
    Table& t = *it->second;
    const bool ok =
        with_decoded(t.type, m.data, [&](const auto& msg) { append(t, m.log_time_ns, m.publish_time_ns, t0, msg); });
    if (!ok) {
      ++undecodable;
      continue;
    }
    if (format != ExportFormat::csv) continue;
    if (t.csv == nullptr) {
      t.csv_path = (std::filesystem::path(out_dir) / (t.name + ".csv")).string();
      t.csv = std::fopen(t.csv_path.c_str(), "w");
      if (t.csv == nullptr) return fail(1, t.csv_path + ": cannot create");
      csv_header(t);
    }
    csv_row(t);
    // Rows are on disk: the column store is only kept for the MAT export.
    for (Column& c : t.columns) {
      c.data.clear();
      c.text.clear();
    }
  }
  if (!cur.status().ok) {
    std::fprintf(stderr, "teleop_record: %s: %s (exported what came before)\n", mcap_path.c_str(),
                 cur.status().error.c_str());
    j["read_error"] = cur.status().error;
  }

  nlohmann::json files = nlohmann::json::array();
  nlohmann::json rows = nlohmann::json::object();
  std::vector<Table*> filled;
  for (auto& [id, t] : tables) {
    if (t->rows == 0) continue;
    rows[t->topic] = t->rows;
    filled.push_back(t.get());
    if (t->csv != nullptr) {
      const bool bad = std::ferror(t->csv) != 0;
      if (std::fclose(t->csv) != 0 || bad) return fail(1, t->csv_path + ": write failed");
      t->csv = nullptr;
      files.push_back(t->csv_path);
    }
  }
#ifdef TELEOP_HAVE_MATIO
  if (format == ExportFormat::mat) {
    const std::string path =
        (std::filesystem::path(out_dir) / (std::filesystem::path(mcap_path).stem().string() + ".mat")).string();
    std::string error;
    if (!write_mat(path, filled, error)) return fail(1, error);
    files.push_back(path);
  }
#endif
  j["files"] = files;
  j["rows"] = rows;
  j["undecodable"] = undecodable;
  j["skipped_channels"] = skipped;
  exit_code = 0;
  return j.dump();
}

}  // namespace teleop::record_tool
