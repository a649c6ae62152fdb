// Shared machinery for models whose dynamics are linear in Theta: each model fills the
// unit-parameter terms of every Theta entry (M_j, C_j, G_j for a mass, K_j q for a
// stiffness, B_j for a damping) and this class sums them and builds the regressor
// column by column, so Y Theta = M a + (C + B) v + K q + G holds by construction.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "teleop/model/model.hpp"

namespace teleop::model {

enum class ParamKind {
  Inertial,   // M, C, G linear in it (a mass, an inertia, a Theta_i of A.3)
  Stiffness,  // K q linear in it
  Damping,    // B(q) linear in it (B diagonal)
};

// Unit-parameter terms, one entry per Theta component.
struct BasisScratch : Data::Scratch {
  std::vector<MatQ> M, C;  // inertial entries only (others left empty)
  std::vector<VecQ> G;
  std::vector<VecQ> Kq;  // stiffness entries: K_j q
  std::vector<VecQ> Bd;  // damping entries: diagonal of B_j(q)
};

// The last evaluation's unit-parameter terms and kinematics, shared by models of one geometry
// (share_bases): a call at bitwise the same (q, qdot) reuses them instead of recomputing.
struct BasisCache {
  BasisScratch bases;
  VecQ q, qdot;
  VecX h;
  MatXQ J, Jdot;
  bool valid = false;
  bool busy = false;  // inside compute_bases (whose own kinematics call must not recurse)
};

class BasisModel : public Model {
 public:
  [[nodiscard]] std::string_view name() const override { return name_; }
  [[nodiscard]] int dof() const override { return dof_; }
  [[nodiscard]] int task_dim() const override { return task_; }
  [[nodiscard]] int num_bodies() const override { return bodies_; }
  [[nodiscard]] int num_params() const override { return static_cast<int>(kinds_.size()); }
  [[nodiscard]] std::span<const std::string> param_names() const override { return names_; }
  [[nodiscard]] VecP params() const override { return theta_; }
  [[nodiscard]] Data make_data() const override;
  void compute_dynamics(Data& d, const VecQ& q, const VecQ& qdot) const final;
  // Also fills everything compute_dynamics fills (one pass for a full evaluation).
  void compute_regressor(Data& d, const VecQ& q, const VecQ& qdot, const VecQ& v, const VecQ& a) const final;
  [[nodiscard]] ParamKind param_kind(int j) const { return kinds_[static_cast<std::size_t>(j)]; }

  // Lets a and b (same class and geometry; Theta may differ) reuse each other's unit-parameter
  // terms when evaluated at bitwise the same (q, qdot): the single-process simulator evaluates
  // the truth plant, the law's model and the monitor's at one state every tick. Results are
  // bitwise those of a fresh evaluation. The models then share mutable state: use them from
  // one thread only. Returns false (and shares nothing) when the two give different terms at
  // two test states, i.e. their geometries differ. Allocates: call at start-up.
  friend bool share_bases(BasisModel& a, BasisModel& b);

  // The same robot with other parameters, sharing this model's evaluation cache (as
  // share_bases): for a model held by const reference, such as the law's, whose implicit step
  // evaluates a prediction model at the state the law has just evaluated. The two then share
  // mutable state: use them from one thread. Allocates: call at start-up.
  [[nodiscard]] std::unique_ptr<Model> with_params_sharing_bases(const VecP& theta) const;

 protected:
  BasisModel(std::string name, int dof, int task_dim, int bodies, std::vector<std::string> names,
             std::vector<ParamKind> kinds, VecP theta);
  // Writes h, J, Jdot into d and every entry's unit-parameter terms into s.
  virtual void compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const = 0;
  void set_name(std::string name) { name_ = std::move(name); }
  // For compute_kinematics of shared models: fills h, J, Jdot from a full evaluation at
  // (q, qdot), made now if the cache does not hold it (the law and the plant ask for the
  // kinematics of the state the whole tick then evaluates). False when not shared.
  bool kinematics_from_shared_bases(Data& d, const VecQ& q, const VecQ& qdot) const;

 private:
  // The unit-parameter terms at (q, qdot), from the shared cache when it holds them;
  // writes h, J, Jdot into d either way.
  const BasisScratch& bases(Data& d, const VecQ& q, const VecQ& qdot) const;
  void sum_dynamics(Data& d, const BasisScratch& s, const VecQ& qdot) const;

  std::string name_;
  int dof_, task_, bodies_;
  std::vector<std::string> names_;
  std::vector<ParamKind> kinds_;
  VecP theta_;
  // Null unless shared (share_bases); mutable: sharing changes no result, only their cost.
  mutable std::shared_ptr<BasisCache> cache_;
};

bool share_bases(BasisModel& a, BasisModel& b);

}  // namespace teleop::model
