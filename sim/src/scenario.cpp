#include "teleop/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "yaml_reader.hpp"

namespace teleop::sim {

namespace {

using detail::Reader;

model::VecQ to_vecq(const std::vector<double>& v) {
  model::VecQ q(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) q[static_cast<Eigen::Index>(i)] = v[i];
  return q;
}
model::VecX to_vecx(const Reader& r, const std::string& key, const std::vector<double>& v) {
  if (v.empty() || v.size() > static_cast<std::size_t>(model::kMaxTask)) r.fail(key, "expected 2 or 3 coordinates");
  model::VecX x(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) x[static_cast<Eigen::Index>(i)] = v[i];
  return x;
}

std::vector<control::BodyPoint> read_points(Reader& r, const std::string& key) {
  std::vector<control::BodyPoint> pts;
  auto nodes = r.seq(key);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    Reader p = r.item(nodes[i], key, i);
    control::BodyPoint bp;
    bp.body = p.integer("body", 0);
    bp.s = p.num("s", 1.0);
    bp.label = p.str("label", "b" + std::to_string(bp.body) + "_" + std::to_string(bp.s));
    p.finish();
    pts.push_back(bp);
  }
  return pts;
}

control::Discretization read_discretization(Reader& r, const std::string& key, control::Discretization def) {
  if (!r.has(key)) return def;
  const auto v = r.str(key);
  if (v == "implicit") return control::Discretization::kImplicit;
  if (v == "explicit") return control::Discretization::kExplicit;
  r.fail(key, "expected implicit or explicit, got '" + v + "'");
}

void read_side(Reader& r, SideSpec& s, const Gains& g, control::LawKind kind, control::Discretization disc) {
  {
    Reader m = r.sub("model");
    s.model.preset = m.str("preset");
    s.model.params = m.list("params");
    s.model.options = m.num_map("options");
    m.finish();
  }
  if (auto pm = r.opt_sub("plant_model")) {
    ModelSpec m;
    m.preset = pm->str("preset");
    m.params = pm->list("params");
    m.options = pm->num_map("options");
    pm->finish();
    s.plant_model = m;
  }
  s.q0 = r.list("q0");
  if (s.q0.empty()) r.fail("q0", "required key missing");
  if (s.q0.size() > static_cast<std::size_t>(model::kMaxDof))
    r.fail("q0", "more than " + std::to_string(model::kMaxDof) + " entries");
  s.qdot0 = r.list("qdot0");
  const int n = static_cast<int>(s.q0.size());
  if (!s.qdot0.empty() && static_cast<int>(s.qdot0.size()) != n)
    r.fail("qdot0", "expected " + std::to_string(n) + " entries like q0");
  auto& L = s.law;
  L.kind = kind;
  L.discretization = read_discretization(r, "discretization", disc);
  L.lambda = g.lambda;
  L.k_r = g.k_r;
  L.k_J = g.k_J;
  L.K = to_vecq(r.scalar_or_list("K", n));
  L.K_sampled_cap = r.num("K_sampled_cap", 0.0);
  if (!(L.K_sampled_cap >= 0)) r.fail("K_sampled_cap", "must be >= 0 (0 = off)");
  const auto th = r.list("theta0");
  if (th.empty()) r.fail("theta0", "required key missing");
  if (th.size() > static_cast<std::size_t>(model::kMaxParams))
    r.fail("theta0", "more than " + std::to_string(model::kMaxParams) + " entries");
  L.theta0 = to_vecq(th).head(static_cast<Eigen::Index>(th.size()));
  L.observer_gain = r.num("observer_gain", L.observer_gain);
  if (!(L.observer_gain >= 0 && L.observer_gain < 1)) r.fail("observer_gain", "must be in [0, 1)");
  const auto pp = r.list("prediction_params");
  if (!pp.empty()) {
    if (pp.size() != th.size())
      r.fail("prediction_params", "expected " + std::to_string(th.size()) + " entries like theta0");
    L.prediction_theta = to_vecq(pp).head(static_cast<Eigen::Index>(pp.size()));
  }
  if (auto rb = r.opt_sub("robust")) {
    L.robust.gamma = rb->num("gamma");
    L.robust.epsilon = rb->num("epsilon");
    rb->finish();
  }
  if (auto d = r.opt_sub("disturbance_rejection")) {
    L.disturbance.enabled = d->boolean("enabled", true);
    L.disturbance.eta = d->num("eta");
    L.disturbance.varepsilon = d->num("varepsilon");
    const auto w0 = d->list("w0");
    if (!w0.empty()) L.disturbance.w0 = to_vecx(*d, "w0", w0);
    d->finish();
  }
  if (auto a = r.opt_sub("adaptive")) {
    const auto gd = a->scalar_or_list("Gamma", static_cast<int>(th.size()));
    L.adaptive.gamma_diag = model::VecP(static_cast<Eigen::Index>(gd.size()));
    for (std::size_t i = 0; i < gd.size(); ++i) L.adaptive.gamma_diag[static_cast<Eigen::Index>(i)] = gd[i];
    a->finish();
  } else if (kind == control::LawKind::kAdaptive) {
    r.fail("adaptive", "law is atsbt but this side has no adaptive: {Gamma: ..} section");
  }
  if (auto l = r.opt_sub("limits")) {
    L.limits.tau_max = l->num("tau_max", L.limits.tau_max);
    L.limits.rate_max_per_s = l->num("tau_rate_max_per_s", L.limits.rate_max_per_s);
    l->finish();
  }
  if (auto p = r.opt_sub("pinv")) {
    L.pinv.det_threshold = p->num("det_threshold", L.pinv.det_threshold);
    L.pinv.mu_max = p->num("mu_max", L.pinv.mu_max);
    p->finish();
  }
  if (auto a = r.opt_sub("actuator")) {
    s.actuator.enabled = a->boolean("enabled", true);
    s.actuator.time_constant_s = a->num("time_constant_s", 0.0);
    s.actuator.dead_time_s = a->num("dead_time_s", 0.0);
    s.actuator.rate_limit_per_s = a->num("rate_limit_per_s", s.actuator.rate_limit_per_s);
    a->finish();
  }
  if (auto f = r.opt_sub("sensor_fault")) {
    if (f->has("bias")) s.sensor_fault.bias = f->scalar_or_list("bias", static_cast<int>(s.q0.size()));
    s.sensor_fault.bias_at_s = f->num("bias_at_s", 0.0);
    s.sensor_fault.freeze_at_s = f->num("freeze_at_s", s.sensor_fault.freeze_at_s);
    s.sensor_fault.freeze_for_s = f->num("freeze_for_s", s.sensor_fault.freeze_for_s);
    if (s.sensor_fault.freeze_for_s <= 0) f->fail("freeze_for_s", "must be > 0");
    f->finish();
  }
}

void apply_override(YAML::Node& root, const std::string& ov, const std::string& file) {
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0) throw ScenarioError(file + ": --set '" + ov + "': expected key=value");
  const std::string key = ov.substr(0, eq), value = ov.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  YAML::Node val;
  try {
    val = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file + ": --set " + key + ": value is not valid YAML: " + e.what());
  }
  // Walk with explicit node copies (yaml-cpp nodes are handles); create maps as needed.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node cur = chain.back();
    YAML::Node next;
    if (cur.IsSequence()) {
      std::size_t idx = 0;
      try {
        idx = std::stoul(parts[i + 0]);
      } catch (...) {
        throw ScenarioError(file + ": --set " + key + ": '" + parts[i] + "' must index a list");
      }
      if (idx >= cur.size()) throw ScenarioError(file + ": --set " + key + ": index " + parts[i] + " out of range");
      next = cur[idx];
    } else {
      if (cur.IsScalar()) throw ScenarioError(file + ": --set " + key + ": '" + parts[i] + "' is not a mapping");
      if (!cur[parts[i]]) cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = cur[parts[i]];
    }
    chain.push_back(next);
  }
  YAML::Node last = chain.back();
  if (last.IsScalar())
    throw ScenarioError(file + ": --set " + key + ": '" + parts.back() + "' is inside a value, not a mapping");
  if (last.IsSequence()) {
    std::size_t idx = 0;
    try {
      idx = std::stoul(parts.back());
    } catch (...) {
      throw ScenarioError(file + ": --set " + key + ": '" + parts.back() + "' must index a list");
    }
    if (idx >= last.size()) throw ScenarioError(file + ": --set " + key + ": index out of range");
    last[idx] = val;
  } else {
    last[parts.back()] = val;
  }
}

}  // namespace

namespace {

// The top level's scalars: mode, times and rates, integrator, law, gains, delay bounds.
void read_top_level(Reader& r, Scenario& sc) {
  sc.name = r.str("name");
  sc.description = r.str("description", "");
  const auto mode = r.str("mode", "teleoperation");
  if (mode == "teleoperation")
    sc.mode = Mode::kTeleoperation;
  else if (mode == "tracking")
    sc.mode = Mode::kTracking;
  else
    r.fail("mode", "expected teleoperation or tracking, got '" + mode + "'");
  sc.duration_s = r.num("duration_s");
  sc.control_rate_hz = r.num("control_rate_hz", sc.control_rate_hz);
  sc.plant_rate_hz = r.num("plant_rate_hz", sc.plant_rate_hz);
  if (!(sc.duration_s > 0)) r.fail("duration_s", "must be > 0");
  if (!(sc.control_rate_hz > 0)) r.fail("control_rate_hz", "must be > 0");
  if (!(sc.plant_rate_hz >= sc.control_rate_hz)) r.fail("plant_rate_hz", "must be >= control_rate_hz");
  const double ratio = sc.plant_rate_hz / sc.control_rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    r.fail("plant_rate_hz", "must be an integer multiple of control_rate_hz");
  const auto integ = r.str("integrator", "rk4");
  if (integ == "rk4")
    sc.integrator = Integrator::kRk4;
  else if (integ == "semi_implicit")
    sc.integrator = Integrator::kSemiImplicit;
  else if (integ == "implicit_damping")
    sc.integrator = Integrator::kImplicitDamping;
  else
    r.fail("integrator", "expected rk4, semi_implicit or implicit_damping, got '" + integ + "'");
  const auto law = r.str("law", "rtsbt");
  if (law == "rtsbt")
    sc.law = control::LawKind::kRobust;
  else if (law == "atsbt")
    sc.law = control::LawKind::kAdaptive;
  else
    r.fail("law", "expected rtsbt or atsbt, got '" + law + "'");
  sc.discretization = read_discretization(r, "discretization", sc.discretization);
  if (auto g = r.opt_sub("gains")) {
    sc.gains.lambda = g->num("lambda", sc.gains.lambda);
    sc.gains.k_r = g->num("k_r", sc.gains.k_r);
    sc.gains.k_J = g->num("k_J", sc.gains.k_J);
    g->finish();
  }
  if (auto d = r.opt_sub("delay")) {
    sc.delay_leader_to_follower_s = d->num("leader_to_follower_s", 0.0);
    sc.delay_follower_to_leader_s = d->num("follower_to_leader_s", 0.0);
    if (sc.delay_leader_to_follower_s < 0 || sc.delay_follower_to_leader_s < 0) d->fail("", "delays must be >= 0");
    d->finish();
  }
  sc.divergence_limit = r.num("divergence_limit", sc.divergence_limit);
}

// follower.subtasks: posture, collision avoidance, curvature limits (4.3).
void read_subtasks(Reader& f, control::SubtaskParams& S) {
  if (auto st = f.opt_sub("subtasks")) {
    S.psi_max_norm = st->num("psi_max_norm", S.psi_max_norm);
    if (auto p = st->opt_sub("posture")) {
      S.posture.enabled = p->boolean("enabled", true);
      S.posture.gain = p->num("gain");
      const auto qr = p->list("q_rest");
      if (qr.size() > static_cast<std::size_t>(model::kMaxDof)) p->fail("q_rest", "too many entries");
      S.posture.q_rest = to_vecq(qr);
      const auto w = p->list("weights");
      if (w.size() > static_cast<std::size_t>(model::kMaxDof)) p->fail("weights", "too many entries");
      if (!w.empty()) S.posture.weights = to_vecq(w);
      p->finish();
    }
    if (auto c = st->opt_sub("collision")) {
      S.collision.enabled = c->boolean("enabled", true);
      S.collision.gain = c->num("gain", 1.0);
      S.collision.r = c->num("r");
      S.collision.R = c->num("R");
      S.collision.inside_margin = c->num("inside_margin", S.collision.inside_margin);
      S.collision.points = read_points(*c, "points");
      c->finish();
    }
    if (auto c = st->opt_sub("curvature_limits")) {
      S.curvature.enabled = c->boolean("enabled", true);
      S.curvature.gain = c->num("gain", 1.0);
      S.curvature.margin = c->num("margin", S.curvature.margin);
      auto nodes = c->seq("limits");
      for (std::size_t i = 0; i < nodes.size(); ++i) {
        Reader li = c->item(nodes[i], "limits", i);
        S.curvature.limits.push_back({li.integer("index", 0), li.num("min"), li.num("max")});
        li.finish();
      }
      c->finish();
    }
    st->finish();
  }
}

// follower.disturbance: a preset and/or sine terms (4.24).
void read_disturbance(Reader& f, Disturbance& w) {
  if (auto d = f.opt_sub("disturbance")) {
    const auto preset = d->str("preset", "");
    if (preset == "eq_4_24")
      w = Disturbance::eq_4_24();
    else if (!preset.empty())
      d->fail("preset", "unknown disturbance preset '" + preset + "' (known: eq_4_24)");
    auto nodes = d->seq("sines");
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      Reader si = d->item(nodes[i], "sines", i);
      SineTerm t;
      t.axis = si.integer("axis", 0);
      t.amplitude = si.num("amplitude");
      t.omega_rad_s = si.num("omega_rad_s");
      t.phase_rad = si.num("phase_rad", 0.0);
      si.finish();
      w.terms.push_back(t);
    }
    d->finish();
  }
}

// operator.input: how a device's readings become the operator's command (docs/input.md).
void read_input(Reader& o, InputSpec& is) {
  if (auto in = o.opt_sub("input")) {
    is.command = in->str("command", is.command);
    if (is.command != "target" && is.command != "force")
      in->fail("command", "expected target or force, got '" + is.command + "'");
    is.scale = in->num("scale", is.scale);
    is.dead_band = in->num("dead_band", is.dead_band);
    if (!(is.dead_band >= 0.0 && is.dead_band < 1.0)) in->fail("dead_band", "must be in [0, 1)");
    is.rate_max = in->num("rate_max", is.rate_max);
    if (!(is.rate_max > 0.0)) in->fail("rate_max", "must be > 0");
    is.workspace_min = in->list("workspace_min");
    is.workspace_max = in->list("workspace_max");
    if (is.workspace_min.size() != is.workspace_max.size())
      in->fail("workspace_max", "workspace_min and workspace_max need the same number of entries");
    is.workspace_half_m = in->num("workspace_half_m", is.workspace_half_m);
    is.silence_timeout_s = in->num("silence_timeout_s", is.silence_timeout_s);
    if (!(is.silence_timeout_s > 0.0)) in->fail("silence_timeout_s", "must be > 0");
    is.hold_damping = in->num("hold_damping", is.hold_damping);
    is.blend_s = in->num("blend_s", is.blend_s);
    if (!(is.blend_s > 0.0)) in->fail("blend_s", "must be > 0");
    for (auto [key, map] :
         {std::pair<const char*, DeviceMapSpec*>{"spacemouse", &is.spacemouse}, {"gamepad", &is.gamepad}}) {
      auto d = in->opt_sub(key);
      if (!d) continue;
      if (d->has("axes")) map->axes = d->strings("axes");
      map->engage_button = d->str("engage_button", map->engage_button);
      map->full_scale = d->num("full_scale", map->full_scale);
      d->finish();
    }
    in->finish();
  }
}

// operator: the scripted spring-damper person and the device mapping.
void read_operator(Reader& r, Scenario& sc) {
  if (auto o = r.opt_sub("operator")) {
    sc.op.stiffness = o->num("stiffness");
    sc.op.damping = o->num("damping");
    sc.op.force_max = o->num("force_max", sc.op.force_max);
    auto nodes = o->seq("schedule");
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      Reader p = o->item(nodes[i], "schedule", i);
      Phase ph;
      ph.start_s = p.num("start_s");
      ph.end_s = p.num("end_s");
      if (!(ph.end_s > ph.start_s)) p.fail("end_s", "must be > start_s");
      const auto tg = p.list("target");
      if (!tg.empty()) ph.target = to_vecx(p, "target", tg);
      p.finish();
      sc.op.schedule.push_back(ph);
    }
    read_input(*o, sc.op.input);
    o->finish();
  }
}

// environment: walls, obstacles, clearance points.
void read_environment(Reader& r, Scenario& sc) {
  if (auto e = r.opt_sub("environment")) {
    auto walls = e->seq("walls");
    for (std::size_t i = 0; i < walls.size(); ++i) {
      Reader w = e->item(walls[i], "walls", i);
      Wall wall;
      wall.normal = to_vecx(w, "normal", w.list("normal"));
      if (wall.normal.norm() < 1e-12) w.fail("normal", "must be non-zero");
      wall.normal.normalize();
      wall.offset = w.num("offset");
      wall.stiffness = w.num("stiffness", wall.stiffness);
      wall.damping = w.num("damping", wall.damping);
      w.finish();
      sc.walls.push_back(wall);
    }
    auto obs = e->seq("obstacles");
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (!obs[i].IsSequence()) e->fail("obstacles." + std::to_string(i), "expected a list of coordinates");
      sc.obstacles.push_back(
          to_vecx(*e, "obstacles." + std::to_string(i), e->as<std::vector<double>>(obs[i], "obstacles", "numbers")));
    }
    sc.clearance_points = read_points(*e, "clearance_points");
    e->finish();
  }
}

// reference: the tracking mode's task-space reference segments.
void read_reference(Reader& r, Scenario& sc) {
  if (auto rf = r.opt_sub("reference")) {
    auto nodes = rf->seq("segments");
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      Reader s = rf->item(nodes[i], "segments", i);
      ReferenceSegment seg;
      seg.start_s = s.num("start_s");
      seg.offset = s.list("offset");
      seg.sin_amp = s.list("sin_amp");
      seg.cos_amp = s.list("cos_amp");
      seg.omega = s.list("omega");
      const auto n = seg.offset.size();
      if (n == 0 || seg.sin_amp.size() != n || seg.cos_amp.size() != n || seg.omega.size() != n)
        s.fail("", "offset, sin_amp, cos_amp and omega need the same non-zero length");
      s.finish();
      sc.reference.segments.push_back(seg);
    }
    rf->finish();
  }
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& file, const std::vector<std::string>& overrides) {
  YAML::Node root = detail::load_root_mapping(text, file);
  for (const auto& ov : overrides) apply_override(root, ov, file);

  Scenario sc;
  sc.file = file;
  Reader r(root, "", sc.file);
  read_top_level(r, sc);

  if (auto l = r.opt_sub("leader")) {
    SideSpec s;
    read_side(*l, s, sc.gains, sc.law, sc.discretization);
    l->finish();
    sc.leader = std::move(s);
  } else if (sc.mode == Mode::kTeleoperation) {
    r.fail("leader", "required section missing (teleoperation mode)");
  }
  {
    Reader f = r.sub("follower");
    read_side(f, sc.follower, sc.gains, sc.law, sc.discretization);
    read_subtasks(f, sc.follower.subtasks);
    read_disturbance(f, sc.follower.disturbance);
    f.finish();
  }
  read_operator(r, sc);
  read_environment(r, sc);
  if (sc.clearance_points.empty()) sc.clearance_points = sc.follower.subtasks.collision.points;
  sc.follower.subtasks.collision.obstacles = sc.obstacles;
  read_reference(r, sc);
  if (sc.mode == Mode::kTracking && sc.reference.segments.empty())
    r.fail("reference", "tracking mode needs reference.segments");
  if (auto o = r.opt_sub("output")) {
    sc.output.log_rate_hz = o->num("log_rate_hz", sc.output.log_rate_hz);
    sc.output.plots = o->boolean("plots", sc.output.plots);
    o->finish();
  }
  for (const char* k : {"monitor", "link", "playout"}) (void)r.has(k);
  sc.monitoring = parse_monitoring_spec(root["monitor"], root["link"], root["playout"], file);
  r.finish();
  return sc;
}

Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides) {
  return parse_scenario(detail::read_text_file(file), file, overrides);
}

void check_environment(const Scenario& sc, int task_dim, int num_bodies) {
  const auto need = [&](const std::string& field, Eigen::Index n) {
    if (n != task_dim)
      throw ScenarioError(sc.file + ": environment." + field + ": need " + std::to_string(task_dim) +
                          " coordinates (the follower's task dimension), got " + std::to_string(n));
  };
  for (std::size_t i = 0; i < sc.walls.size(); ++i)
    need("walls." + std::to_string(i) + ".normal", sc.walls[i].normal.size());
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) need("obstacles." + std::to_string(i), sc.obstacles[i].size());
  for (const auto& bp : sc.clearance_points)
    if (bp.body < 0 || bp.body >= num_bodies)
      throw ScenarioError(sc.file + ": environment.clearance_points: body " + std::to_string(bp.body) +
                          " out of range (the follower has " + std::to_string(num_bodies) + ")");
}

}  // namespace teleop::sim
