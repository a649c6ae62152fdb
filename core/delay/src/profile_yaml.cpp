// Link-profile YAML parsing (start-up only).
#include "teleop/delay/profile_yaml.hpp"

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <stdexcept>

#include "teleop/delay/trace.hpp"
#include "teleop/delay/yaml_fields.hpp"

namespace teleop::delay {

namespace {

using namespace yaml;

JitterConfig parse_jitter(const YAML::Node& n, const Ctx& c) {
  check_keys(n, c,
             {"kind", "min_s", "min_ms", "max_s", "max_ms", "sigma_s", "sigma_ms", "scale_s", "scale_ms", "shape",
              "correlation", "clip_s", "clip_ms"});
  JitterConfig j;
  if (!n["kind"]) c.sub("kind").error("missing (none, uniform, normal, pareto)");
  const auto kind = as_string(n["kind"], c.sub("kind"));
  if (kind == "none")
    j.kind = JitterKind::kNone;
  else if (kind == "uniform")
    j.kind = JitterKind::kUniform;
  else if (kind == "normal")
    j.kind = JitterKind::kNormal;
  else if (kind == "pareto")
    j.kind = JitterKind::kPareto;
  else
    c.sub("kind").error("unknown jitter kind '" + kind + "' (none, uniform, normal, pareto)");
  j.min_s = opt_time(n, c, "min").value_or(0.0);
  j.max_s = opt_time(n, c, "max").value_or(0.0);
  j.sigma_s = nonneg(opt_time(n, c, "sigma").value_or(0.0), c.sub("sigma_s"));
  j.scale_s = nonneg(opt_time(n, c, "scale").value_or(0.0), c.sub("scale_s"));
  j.shape = opt_double(n, c, "shape").value_or(3.0);
  j.correlation = opt_double(n, c, "correlation").value_or(0.0);
  j.clip_s = nonneg(opt_time(n, c, "clip").value_or(0.0), c.sub("clip_s"));
  if (j.kind == JitterKind::kUniform && !(j.max_s >= j.min_s)) c.sub("max_s").error("uniform jitter needs max >= min");
  if (j.kind == JitterKind::kPareto && j.shape <= 0.0) c.sub("shape").error("Pareto shape must be > 0");
  if (j.correlation < 0.0 || j.correlation >= 1.0) c.sub("correlation").error("must be in [0, 1)");
  return j;
}

LossConfig parse_loss(const YAML::Node& n, const Ctx& c) {
  check_keys(n, c, {"kind", "p", "p_good_bad", "p_bad_good", "loss_good", "loss_bad"});
  LossConfig l;
  if (!n["kind"]) c.sub("kind").error("missing (none, iid, gilbert_elliott)");
  const auto kind = as_string(n["kind"], c.sub("kind"));
  if (kind == "none")
    l.kind = LossKind::kNone;
  else if (kind == "iid")
    l.kind = LossKind::kIid;
  else if (kind == "gilbert_elliott")
    l.kind = LossKind::kGilbertElliott;
  else
    c.sub("kind").error("unknown loss kind '" + kind + "' (none, iid, gilbert_elliott)");
  l.p = prob(n, c, "p", 0.0);
  l.p_good_bad = prob(n, c, "p_good_bad", 0.0);
  l.p_bad_good = prob(n, c, "p_bad_good", 1.0);
  l.loss_good = prob(n, c, "loss_good", 0.0);
  l.loss_bad = prob(n, c, "loss_bad", 1.0);
  return l;
}

}  // namespace

LinkProfile parse_link_profile(const YAML::Node& node, const std::string& file, const std::string& field,
                               std::uint64_t default_seed) {
  const Ctx c{file, field};
  LinkProfile p;
  p.seed = default_seed;
  if (!node || node.IsNull()) return p;
  check_keys(node, c, {"delay_s", "delay_ms", "jitter", "loss", "duplicate", "reorder", "bandwidth", "trace", "seed"});
  p.delay_s = nonneg(opt_time(node, c, "delay").value_or(0.0), c.sub("delay_s"));
  if (const auto j = node["jitter"]) p.jitter = parse_jitter(j, c.sub("jitter"));
  if (const auto l = node["loss"]) p.loss = parse_loss(l, c.sub("loss"));
  if (const auto d = node["duplicate"]) {
    const auto cd = c.sub("duplicate");
    check_keys(d, cd, {"p", "gap_s", "gap_ms"});
    p.duplicate_p = prob(d, cd, "p", 0.0);
    p.duplicate_gap_s = nonneg(opt_time(d, cd, "gap").value_or(0.0), cd.sub("gap_s"));
  }
  if (const auto r = node["reorder"]) p.allow_reorder = as_bool(r, c.sub("reorder"));
  if (const auto b = node["bandwidth"]) {
    const auto cb = c.sub("bandwidth");
    check_keys(b, cb, {"rate_bytes_per_s", "rate_kbit_per_s", "bucket_bytes", "queue_limit_s", "queue_limit_ms"});
    const auto bps = opt_double(b, cb, "rate_bytes_per_s");
    const auto kbit = opt_double(b, cb, "rate_kbit_per_s");
    if (bps && kbit) cb.error("give either rate_bytes_per_s or rate_kbit_per_s, not both");
    p.bandwidth.rate_bytes_per_s = nonneg(bps ? *bps : kbit.value_or(0.0) * 125.0, cb.sub("rate"));
    p.bandwidth.bucket_bytes = nonneg(opt_double(b, cb, "bucket_bytes").value_or(1500.0), cb.sub("bucket_bytes"));
    p.bandwidth.queue_limit_s = nonneg(opt_time(b, cb, "queue_limit").value_or(1.0), cb.sub("queue_limit_s"));
  }
  if (const auto t = node["trace"]) {
    const auto ct = c.sub("trace");
    std::string rel;
    bool loop = true;
    if (t.IsScalar()) {
      rel = t.as<std::string>();
    } else {
      check_keys(t, ct, {"file", "loop"});
      if (!t["file"]) ct.sub("file").error("missing trace file");
      rel = as_string(t["file"], ct.sub("file"));
      if (const auto l = t["loop"]) loop = as_bool(l, ct.sub("loop"));
    }
    std::filesystem::path path(rel);
    if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
    p.trace.path = path.string();
    p.trace.loop = loop;
    try {
      p.trace.delay_s = load_trace(p.trace.path);
    } catch (const std::runtime_error& e) {
      ct.error(e.what());
    }
  }
  if (const auto s = node["seed"]) {
    try {
      p.seed = s.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      c.sub("seed").error("expected a non-negative integer");
    }
  }
  return p;
}

LinkProfiles parse_link_profiles(const YAML::Node& section, const std::string& file, const std::string& field) {
  LinkProfiles out;
  out.leader_to_follower.seed = 1;
  out.follower_to_leader.seed = 2;
  if (!section || section.IsNull()) return out;
  const Ctx c{file, field};
  check_keys(section, c, {"leader_to_follower", "follower_to_leader"});
  out.leader_to_follower =
      parse_link_profile(section["leader_to_follower"], file, c.sub("leader_to_follower").field, 1);
  out.follower_to_leader =
      parse_link_profile(section["follower_to_leader"], file, c.sub("follower_to_leader").field, 2);
  return out;
}

PlayoutConfig parse_playout_config(const YAML::Node& node, const std::string& file, const std::string& field) {
  PlayoutConfig pc;
  if (!node || node.IsNull()) return pc;
  const Ctx c{file, field};
  check_keys(node, c,
             {"delay_s", "delay_ms", "period_s", "period_ms", "bridge", "max_extrapolation_s", "max_extrapolation_ms",
              "gap_factor", "interpolate", "discard_late", "delay_slew", "capacity"});
  pc.delay_s = nonneg(opt_time(node, c, "delay").value_or(pc.delay_s), c.sub("delay_s"));
  pc.period_s = positive(opt_time(node, c, "period").value_or(pc.period_s), c.sub("period_s"));
  if (const auto b = node["bridge"]) {
    const std::string v = as_string(b, c.sub("bridge"));
    if (v == "hold")
      pc.bridge = BridgeMode::kHold;
    else if (v == "extrapolate")
      pc.bridge = BridgeMode::kExtrapolate;
    else
      c.sub("bridge").error("unknown bridge '" + v + "' (hold, extrapolate)");
  }
  pc.max_extrapolation_s =
      nonneg(opt_time(node, c, "max_extrapolation").value_or(pc.max_extrapolation_s), c.sub("max_extrapolation_s"));
  pc.gap_factor = positive(opt_double(node, c, "gap_factor").value_or(pc.gap_factor), c.sub("gap_factor"));
  pc.interpolate = opt_bool(node, c, "interpolate").value_or(pc.interpolate);
  pc.discard_late = opt_bool(node, c, "discard_late").value_or(pc.discard_late);
  pc.delay_slew = positive(opt_double(node, c, "delay_slew").value_or(pc.delay_slew), c.sub("delay_slew"));
  if (const auto n = node["capacity"]) {
    pc.capacity = as_count(n, c.sub("capacity"));
    // The buffer is allocated at start-up: 2 .. 1e6 samples (1000 s at 1 kHz) keeps it in memory.
    if (pc.capacity < 2 || pc.capacity > 1'000'000) c.sub("capacity").error("must be 2 .. 1000000 samples");
  }
  return pc;
}

LinkProfiles load_link_profiles(const std::string& file, const std::string& section) {
  return parse_link_profiles(yaml::at_path(yaml::load_file(file), file, section), file, section);
}

}  // namespace teleop::delay
