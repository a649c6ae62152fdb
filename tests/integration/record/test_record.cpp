// teleop_record as a process against in-process publishers of both vendors: every sample is in
// the file with the bytes that decode to what was sent, channels and schemas say where it came
// from; SIGKILL keeps every flushed chunk; rotation splits without loss; the exports hold the values.
#include <gtest/gtest.h>

#include "record_support.hpp"
#include "teleop/record/mcap_reader.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/raw_capture.hpp"
#include "teleop/transport/topics.hpp"

#ifdef TELEOP_HAVE_MATIO
#include <matio.h>
#endif

#include <fcntl.h>
#include <sys/stat.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace {

using namespace std::chrono_literals;
namespace tp = teleop::transport;
namespace rec = teleop::record;
using namespace teleop::test;

// Two private domains per test process (ctest runs the cases in parallel).
int domain_a() { return 100 + (::getpid() % 50) * 2; }
int domain_b() { return domain_a() + 1; }

const rec::Channel* find_channel(const rec::McapReader& r, const std::string& topic) {
  for (const auto& [id, ch] : r.channels())
    if (ch.topic == topic) return &ch;
  return nullptr;
}

struct Seen {
  std::vector<tp::TaskSpaceState> states;
  std::vector<std::uint32_t> sequences;
  bool times_ok = true;
};

// Every message of `topic` decoded; log and publish times must be on the recorder's wall clock.
Seen read_states(const rec::McapReader& r, const std::string& topic, std::int64_t t_start_ns) {
  Seen s;
  rec::MessageFilter f;
  f.topics = {topic};
  rec::MessageCursor cur = r.messages(f);
  rec::MessageView m;
  while (cur.next(m)) {
    tp::TaskSpaceState st;
    EXPECT_TRUE(tp::decode_cdr(m.data, st)) << topic << " message " << s.states.size() << " does not decode";
    s.states.push_back(st);
    s.sequences.push_back(m.sequence);
    const auto start = static_cast<std::uint64_t>(t_start_ns);
    if (m.publish_time_ns < start || m.log_time_ns < m.publish_time_ns) s.times_ok = false;
  }
  EXPECT_TRUE(cur.status().ok) << cur.status().error;
  return s;
}

void expect_all_states(const Seen& s, std::uint32_t session, std::uint64_t n, const std::string& what) {
  ASSERT_EQ(s.states.size(), n) << what;
  for (std::uint64_t k = 0; k < n; ++k) {
    EXPECT_EQ(s.states[k], make_state(k + 1, session)) << what << " sample " << k + 1;
    EXPECT_EQ(s.sequences[k], k + 1) << what;
  }
  EXPECT_TRUE(s.times_ok) << what << ": publish time not between the start and the log time";
}

class TeleopRecord : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = teleop::test::fresh_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    qos_file = write_test_qos(dir);
    qos = tp::load_qos_profile(qos_file);
    t_start = realtime_ns();
  }
  std::string dir, qos_file;
  tp::QosProfile qos;
  std::int64_t t_start{0};
};

// One process records both sides of a relay: Fast DDS on one domain (fed by a Cyclone writer),
// Cyclone DDS on the other (fed by a Fast DDS writer).
TEST_F(TeleopRecord, RecordsEverySampleOfBothVendorsWithItsBytesAndMetadata) {
  const std::string out = dir + "/session.mcap";
  Recorder r(dir, {"--dds", "fastdds", "--domain", std::to_string(domain_a()), "--dds2", "cyclonedds", "--domain2",
                   std::to_string(domain_b()), "--qos", qos_file, "--out", out, "--compression", "lz4"});
  Publisher pa(tp::Vendor::cyclonedds, domain_a(), qos);
  Publisher pb(tp::Vendor::fastdds, domain_b(), qos);
  ASSERT_TRUE(r.wait_matched(tp::topics::kLeaderState, tp::Vendor::fastdds, domain_a())) << teleop::test::slurp(r.log);
  ASSERT_TRUE(r.wait_matched(tp::topics::kLeaderState, tp::Vendor::cyclonedds, domain_b()))
      << teleop::test::slurp(r.log);
  ASSERT_TRUE(pa.state.wait_for_match(10s));
  ASSERT_TRUE(pb.state.wait_for_match(10s));
  constexpr std::uint64_t kN = 200;
  publish(pa, 11, kN, 500us);
  publish(pb, 22, kN, 500us);
  std::this_thread::sleep_for(500ms);
  r.proc->signal(SIGINT);
  ASSERT_EQ(r.proc->wait_for(20s), 0) << teleop::test::slurp(r.log);

  const auto summary = summary_of(r.log);
  ASSERT_TRUE(summary) << teleop::test::slurp(r.log);
  EXPECT_EQ(summary->at("dropped"), 0);
  EXPECT_EQ(summary->at("undecodable"), 0);
  EXPECT_EQ(summary->at("written"), summary->at("received"));
  EXPECT_GE(summary->at("written").get<std::uint64_t>(), 2 * kN + 2);
  int state_channels = 0;
  for (const auto& c : summary->at("channels")) {
    if (c["topic"].get<std::string>().find("/state") == std::string::npos) continue;
    ++state_channels;
    EXPECT_EQ(c["first_seq"], 1) << c.dump() << ": the whole stream, from its first sample";
    EXPECT_EQ(c["seq_missing"], 0) << c.dump();
  }
  EXPECT_EQ(state_channels, 2);

  rec::McapReader reader;
  ASSERT_TRUE(reader.open(out).ok);
  EXPECT_TRUE(reader.report().used_summary) << reader.report().summary_problem;
  for (const auto& [vendor, domain, session] :
       {std::tuple{tp::Vendor::fastdds, domain_a(), 11u}, std::tuple{tp::Vendor::cyclonedds, domain_b(), 22u}}) {
    const std::string prefix = std::string(tp::to_string(vendor)) + "/d" + std::to_string(domain) + "/";
    const rec::Channel* ch = find_channel(reader, prefix + tp::topics::kLeaderState);
    ASSERT_NE(ch, nullptr) << prefix;
    EXPECT_EQ(ch->message_encoding, "cdr");
    EXPECT_EQ(ch->metadata.at("vendor"), tp::to_string(vendor));
    EXPECT_EQ(ch->metadata.at("domain"), std::to_string(domain));
    EXPECT_EQ(ch->metadata.at("dds_topic"), tp::topics::kLeaderState);
    const rec::Schema& schema = reader.schemas().at(ch->schema_id);
    EXPECT_EQ(schema.encoding, "omgidl");
    EXPECT_EQ(schema.name, "teleop::msg::dds_::TaskSpaceState_");
    const std::string idl(schema.data.begin(), schema.data.end());
    EXPECT_NE(idl.find("struct TaskSpaceState_"), std::string::npos);
    EXPECT_NE(idl.find("module dds_"), std::string::npos);

    expect_all_states(read_states(reader, prefix + tp::topics::kLeaderState, t_start), session, kN, prefix);

    // The announce (transient local) is there once, and decodes to what was sent.
    rec::MessageFilter f;
    f.topics = {prefix + tp::topics::kLeaderAnnounce};
    rec::MessageCursor cur = reader.messages(f);
    rec::MessageView m;
    int announces = 0;
    while (cur.next(m)) {
      tp::SessionAnnounce a;
      ASSERT_TRUE(tp::decode_cdr(m.data, a));
      EXPECT_EQ(a, make_announce(session));
      EXPECT_EQ(m.schema->name, "teleop::msg::dds_::SessionAnnounce_");
      ++announces;
    }
    EXPECT_EQ(announces, 1) << prefix;
  }
}

TEST_F(TeleopRecord, SigkillLeavesEveryFlushedChunkReadable) {
  const std::string out = dir + "/killed.mcap";
  Recorder r(dir, {"--dds", "cyclonedds", "--domain", std::to_string(domain_a()), "--qos", qos_file, "--out", out,
                   "--flush-s", "0.2"});
  Publisher pub(tp::Vendor::fastdds, domain_a(), qos);
  ASSERT_TRUE(r.wait_matched(tp::topics::kLeaderState, tp::Vendor::cyclonedds, domain_a()))
      << teleop::test::slurp(r.log);
  ASSERT_TRUE(pub.state.wait_for_match(10s));
  constexpr std::uint64_t kN = 150;
  publish(pub, 5, kN, 500us);
  std::this_thread::sleep_for(1s);  // several flush periods after the last sample
  r.proc->signal(SIGKILL);
  ASSERT_EQ(r.proc->wait_for(10s), 128 + SIGKILL);
  EXPECT_FALSE(summary_of(r.log)) << "a killed recorder cannot have printed its summary";

  rec::McapReader reader;
  ASSERT_TRUE(reader.open(out).ok);
  EXPECT_FALSE(reader.report().used_summary);
  EXPECT_GE(reader.report().chunks, 1u);
  expect_all_states(read_states(reader, tp::topics::kLeaderState, t_start), 5, kN, "after SIGKILL");
}

void expect_rotation(const std::string& dir, const std::string& qos_file, const tp::QosProfile& qos,
                     std::int64_t t_start, const std::vector<std::string>& rotate_args) {
  const std::string out = dir + "/rot.mcap";
  std::vector<std::string> args = {"--dds",         "fastdds", "--domain", std::to_string(domain_a()),
                                   "--qos",         qos_file,  "--out",    out,
                                   "--compression", "none"};
  args.insert(args.end(), rotate_args.begin(), rotate_args.end());
  Recorder r(dir, args);
  Publisher pub(tp::Vendor::fastdds, domain_a(), qos);
  ASSERT_TRUE(r.wait_matched(tp::topics::kLeaderState, tp::Vendor::fastdds, domain_a())) << teleop::test::slurp(r.log);
  ASSERT_TRUE(pub.state.wait_for_match(10s));
  constexpr std::uint64_t kN = 300;
  publish(pub, 3, kN, 4ms);
  r.proc->signal(SIGTERM);
  ASSERT_EQ(r.proc->wait_for(20s), 0) << teleop::test::slurp(r.log);
  const auto summary = summary_of(r.log);
  ASSERT_TRUE(summary);
  const auto files = summary->at("files").get<std::vector<std::string>>();
  ASSERT_GE(files.size(), 3u);
  EXPECT_EQ(files.front(), dir + "/rot-0001.mcap");
  Seen all;
  for (const std::string& f : files) {
    rec::McapReader reader;
    ASSERT_TRUE(reader.open(f).ok) << f;
    EXPECT_TRUE(reader.report().used_summary) << f;
    ASSERT_NE(find_channel(reader, tp::topics::kLeaderState), nullptr) << f << " lacks the channel";
    const Seen s = read_states(reader, tp::topics::kLeaderState, t_start);
    all.states.insert(all.states.end(), s.states.begin(), s.states.end());
    all.sequences.insert(all.sequences.end(), s.sequences.begin(), s.sequences.end());
    all.times_ok = all.times_ok && s.times_ok;
  }
  expect_all_states(all, 3, kN, "over all parts");
}

TEST_F(TeleopRecord, RotationByTimeSplitsIntoNumberedFilesWithoutLosingASample) {
  expect_rotation(dir, qos_file, qos, t_start, {"--rotate-s", "0.3"});
}

// 300 states of 196 bytes uncompressed are about 60 kB: at least three parts of 20 kB.
TEST_F(TeleopRecord, RotationBySizeSplitsIntoNumberedFilesWithoutLosingASample) {
  expect_rotation(dir, qos_file, qos, t_start, {"--rotate-mb", "0.02"});
}

// The output is a FIFO that nobody reads (pipe buffer 4 KiB): the writer thread blocks in its
// first chunk write while DDS keeps delivering, so the receive queue fills and samples are dropped.
// Every one must be counted, warned about, and the file must hold exactly the others.
TEST_F(TeleopRecord, DropsWhileTheWriterIsStalledAreCountedAndReported) {
  const std::string fifo = dir + "/stalled.mcap";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const int rfd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(rfd, 0);
  (void)::fcntl(rfd, F_SETPIPE_SZ, 4096);
  Recorder r(dir, {"--dds", "fastdds", "--domain", std::to_string(domain_a()), "--qos", qos_file, "--out", fifo,
                   "--compression", "none", "--flush-s", "0.05", "--topic", tp::topics::kLeaderState});
  Publisher pub(tp::Vendor::cyclonedds, domain_a(), qos);
  ASSERT_TRUE(r.wait_matched(tp::topics::kLeaderState, tp::Vendor::fastdds, domain_a())) << teleop::test::slurp(r.log);
  ASSERT_TRUE(pub.state.wait_for_match(10s));
  constexpr std::uint64_t kN = 12000;  // more than the queue's 8192 slots
  for (std::uint64_t k = 1; k <= kN; ++k) {
    ASSERT_TRUE(pub.state.write(make_state(k, 4)));
    if (k % 8 == 0) std::this_thread::sleep_for(200us);
  }
  ASSERT_TRUE(wait_for_log(r.log, "WARNING", 10s)) << teleop::test::slurp(r.log);

  // Unblock the writer: read the stream to its end while the recorder shuts down.
  std::vector<std::uint8_t> bytes;
  ASSERT_EQ(::fcntl(rfd, F_SETFL, 0), 0);
  std::thread drain([&] {
    std::uint8_t buf[65536];
    for (;;) {
      const ssize_t n = ::read(rfd, buf, sizeof(buf));
      if (n <= 0) break;
      bytes.insert(bytes.end(), buf, buf + n);
    }
  });
  r.proc->signal(SIGINT);
  const int rc = r.proc->wait_for(30s);
  drain.join();
  ::close(rfd);
  ASSERT_EQ(rc, 0) << teleop::test::slurp(r.log);

  const auto summary = summary_of(r.log);
  ASSERT_TRUE(summary) << teleop::test::slurp(r.log);
  const auto received = summary->at("received").get<std::uint64_t>();
  const auto dropped = summary->at("dropped").get<std::uint64_t>();
  const auto written = summary->at("written").get<std::uint64_t>();
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(written + dropped, received);
  EXPECT_LE(received, kN);
  ASSERT_EQ(summary->at("channels").size(), 1u);
  EXPECT_EQ(summary->at("channels")[0].at("dropped").get<std::uint64_t>(), dropped);

  rec::McapReader reader;
  ASSERT_TRUE(reader.open_memory(bytes).ok);
  EXPECT_TRUE(reader.report().used_summary) << reader.report().summary_problem;
  rec::MessageCursor cur = reader.messages();
  rec::MessageView m;
  std::uint64_t n = 0, last_seq = 0;
  while (cur.next(m)) {
    tp::TaskSpaceState st;
    ASSERT_TRUE(tp::decode_cdr(m.data, st));
    EXPECT_EQ(st, make_state(st.seq, 4));
    EXPECT_GT(st.seq, last_seq);  // what was kept is in order, none twice
    last_seq = st.seq;
    ++n;
  }
  EXPECT_EQ(n, written);
}

// Records a short session for the export tests.
std::string record_session(const std::string& dir, const std::string& qos_file, const tp::QosProfile& qos,
                           std::uint64_t n) {
  const std::string out = dir + "/session.mcap";
  Recorder r(dir, {"--dds", "fastdds", "--domain", std::to_string(domain_a()), "--qos", qos_file, "--out", out});
  Publisher pub(tp::Vendor::cyclonedds, domain_a(), qos);
  EXPECT_TRUE(r.wait_matched(tp::topics::kLeaderState, tp::Vendor::fastdds, domain_a())) << teleop::test::slurp(r.log);
  EXPECT_TRUE(pub.state.wait_for_match(10s));
  publish(pub, 9, n, 1ms);
  std::this_thread::sleep_for(300ms);
  r.proc->signal(SIGINT);
  EXPECT_EQ(r.proc->wait_for(20s), 0) << teleop::test::slurp(r.log);
  return out;
}

int run_export(const std::string& dir, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {kRecord};
  argv.insert(argv.end(), args.begin(), args.end());
  Proc p(argv, dir + "/export.log");
  return p.wait_for(30s);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  return out;
}

TEST_F(TeleopRecord, CsvExportHasOneRowPerMessageWithTheSentValues) {
  constexpr std::uint64_t kN = 60;
  const std::string file = record_session(dir, qos_file, qos, kN);
  const std::string csv_dir = dir + "/csv";
  ASSERT_EQ(run_export(dir, {"--export", "csv", file, "--out", csv_dir}), 0)
      << teleop::test::slurp(dir + "/export.log");
  std::ifstream in(csv_dir + "/rt_teleop_leader_state.csv");
  ASSERT_TRUE(in.good());
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const auto header = split(line);
  ASSERT_FALSE(header.empty());
  EXPECT_EQ(header.front(), "log_time_ns");
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* c : {"publish_time_ns", "seq", "stamp_ns", "x_0", "x_2", "force_2", "storage_7", "energy_in"})
    ASSERT_TRUE(col.count(c)) << "missing column " << c << " in " << line;
  std::uint64_t rows = 0;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    ++rows;
    const tp::TaskSpaceState want = make_state(rows, 9);
    EXPECT_EQ(std::stoull(cells[col["seq"]]), want.seq);
    EXPECT_EQ(std::stoll(cells[col["stamp_ns"]]), want.stamp_ns);
    EXPECT_EQ(std::strtod(cells[col["x_0"]].c_str(), nullptr), want.x[0]);  // shortest round-trip text: exact
    EXPECT_EQ(std::strtod(cells[col["x_2"]].c_str(), nullptr), want.x[2]);
    EXPECT_EQ(std::strtod(cells[col["force_2"]].c_str(), nullptr), want.force[2]);
    EXPECT_EQ(std::strtod(cells[col["storage_7"]].c_str(), nullptr), want.storage[7]);
    EXPECT_EQ(std::strtod(cells[col["energy_in"]].c_str(), nullptr), want.energy_in);
    EXPECT_GE(std::stoull(cells[0]), std::stoull(cells[col["publish_time_ns"]]));
  }
  EXPECT_EQ(rows, kN);
  std::ifstream ann(csv_dir + "/rt_teleop_leader_announce.csv");
  ASSERT_TRUE(std::getline(ann, line));
  EXPECT_NE(line.find("model_name"), std::string::npos);
  ASSERT_TRUE(std::getline(ann, line));
  EXPECT_NE(line.find("\"elbow3_sim\""), std::string::npos) << line;
}

#ifdef TELEOP_HAVE_MATIO
TEST_F(TeleopRecord, MatExportHoldsOneStructOfColumnsPerTopic) {
  constexpr std::uint64_t kN = 40;
  const std::string file = record_session(dir, qos_file, qos, kN);
  ASSERT_EQ(run_export(dir, {"--export", "mat", file, "--out", dir}), 0) << teleop::test::slurp(dir + "/export.log");
  mat_t* mat = Mat_Open((dir + "/session.mat").c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(mat, nullptr);
  matvar_t* st = Mat_VarRead(mat, "rt_teleop_leader_state");
  ASSERT_NE(st, nullptr);
  EXPECT_EQ(st->class_type, MAT_C_STRUCT);
  matvar_t* seq = Mat_VarGetStructFieldByName(st, "seq", 0);
  ASSERT_NE(seq, nullptr);
  EXPECT_EQ(seq->class_type, MAT_C_UINT64);
  ASSERT_EQ(seq->dims[0], kN);
  EXPECT_EQ(seq->dims[1], 1u);
  const auto* seqs = static_cast<const std::uint64_t*>(seq->data);
  matvar_t* x = Mat_VarGetStructFieldByName(st, "x", 0);
  ASSERT_NE(x, nullptr);
  ASSERT_EQ(x->dims[0], kN);
  ASSERT_EQ(x->dims[1], 3u);
  const auto* xs = static_cast<const double*>(x->data);  // column-major: x(:,1) first
  for (std::size_t k = 0; k < kN; ++k) {
    const tp::TaskSpaceState want = make_state(k + 1, 9);
    EXPECT_EQ(seqs[k], want.seq);
    EXPECT_EQ(xs[k], want.x[0]);
    EXPECT_EQ(xs[2 * kN + k], want.x[2]);
  }
  matvar_t* t = Mat_VarGetStructFieldByName(st, "log_time_ns", 0);
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->class_type, MAT_C_UINT64);
  Mat_VarFree(st);
  matvar_t* ann = Mat_VarRead(mat, "rt_teleop_leader_announce");
  ASSERT_NE(ann, nullptr);
  matvar_t* name = Mat_VarGetStructFieldByName(ann, "model_name", 0);
  ASSERT_NE(name, nullptr);
  EXPECT_EQ(name->class_type, MAT_C_CELL);
  Mat_VarFree(ann);
  Mat_Close(mat);
}
#endif

TEST(TeleopRecordCli, HelpListsExamplesAndBadPairsAreRefused) {
  const std::string dir = teleop::test::fresh_dir("cli");
  {
    Proc p({kRecord, "--help"}, dir + "/help.log");
    EXPECT_EQ(p.wait_for(10s), 0);
  }
  const std::string help = teleop::test::slurp(dir + "/help.log");
  EXPECT_NE(help.find("Examples:"), std::string::npos);
  EXPECT_NE(help.find("--rotate-mb"), std::string::npos);
  {
    Proc p({kRecord, "--dds", "fastdds", "--dds", "cyclonedds", "--domain", "1"}, dir + "/bad.log");
    EXPECT_EQ(p.wait_for(10s), 2);
  }
  EXPECT_NE(teleop::test::slurp(dir + "/bad.log").find("one --domain per --dds"), std::string::npos);
  {
    Proc p({kRecord, "--topic", "rt/teleop/nonsense"}, dir + "/topic.log");
    EXPECT_EQ(p.wait_for(10s), 2);
  }
  EXPECT_NE(teleop::test::slurp(dir + "/topic.log").find("not a teleop topic"), std::string::npos);
  {
    Proc p({kRecord, "--export", "csv", dir + "/missing.mcap", "--out", dir}, dir + "/missing.log");
    EXPECT_EQ(p.wait_for(10s), 1);
  }
}

// --duration ends a recording with nothing on the wire: exit 0, a summary, an indexed empty file
// that still lists every channel with its schema.
TEST(TeleopRecordCli, DurationEndsAnIdleRecordingWithAnIndexedFile) {
  const std::string dir = teleop::test::fresh_dir("idle");
  const std::string out = dir + "/idle.mcap";
  Proc p({kRecord, "--dds", "cyclonedds", "--domain", std::to_string(domain_b()), "--duration", "0.5", "--out", out},
         dir + "/idle.log");
  ASSERT_EQ(p.wait_for(20s), 0) << teleop::test::slurp(dir + "/idle.log");
  const auto summary = summary_of(dir + "/idle.log");
  ASSERT_TRUE(summary);
  EXPECT_EQ(summary->at("written"), 0);
  rec::McapReader reader;
  ASSERT_TRUE(reader.open(out).ok);
  EXPECT_TRUE(reader.report().used_summary);
  EXPECT_EQ(reader.channels().size(), 13u);  // 8 node topics + the operator's commands + 4 ping topics
  EXPECT_EQ(reader.schemas().size(), 5u);    // one per wire type
  ASSERT_TRUE(reader.statistics());
  EXPECT_EQ(reader.statistics()->message_count, 0u);
}

}  // namespace
