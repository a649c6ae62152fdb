#include "spatial_segment.hpp"

#include <cmath>

#include "teleop/model/rotation_series.hpp"
#include "teleop/model/series.hpp"

namespace teleop::model::spatial {

using Eigen::Vector3d;

// (4.2.1): R_s = Rz(phi) Ry(theta s) Rz(-phi), t_s = L [c_phi s F, s_phi s F, s G](theta s).
// Angular velocity of R_s per coordinate: w_theta = s Rz(phi) e_y, w_phi = e_z - R_s e_z;
// every partial below is differentiated by hand. The shipped scenarios depend on the last bit
// of these results (docs/model.md): keep the operations and their order.
void local_bend_angle(double L, double s, double th, double ph, double thd, double phd, SegmentLocal& out) noexcept {
  const double x = th * s;
  const ArcFunctions a = arc_functions(x);
  const double f = s * a.F, ft = s * s * a.dF, ftt = s * s * s * a.ddF;
  const double g = s * a.G, gt = s * s * a.dG, gtt = s * s * s * a.ddG;
  const double cp = std::cos(ph), sp = std::sin(ph);
  const double sa = x * a.G, omc = x * a.F, ca = 1.0 - omc;  // sin, 1 - cos, cos of theta s

  const Vector3d dt_th(L * cp * ft, L * sp * ft, L * gt);
  const Vector3d dt_ph(-L * sp * f, L * cp * f, 0.0);
  const Vector3d dt_thth(L * cp * ftt, L * sp * ftt, L * gtt);
  const Vector3d dt_thph(-L * sp * ft, L * cp * ft, 0.0);
  const Vector3d dt_phph(-L * cp * f, -L * sp * f, 0.0);
  const Vector3d dw_th_ph(-s * cp, -s * sp, 0.0);
  const Vector3d dw_ph_th(-s * cp * ca, -s * sp * ca, s * sa);
  const Vector3d dw_ph_ph(sp * sa, -cp * sa, 0.0);

  out.R << cp * cp * ca + sp * sp, -cp * sp * omc, cp * sa, -sp * cp * omc, sp * sp * ca + cp * cp, sp * sa, -sa * cp,
      -sa * sp, ca;
  out.t = Vector3d(L * cp * f, L * sp * f, L * g);
  out.tdot = dt_th * thd + dt_ph * phd;
  out.dt[0] = dt_th;
  out.dt[1] = dt_ph;
  out.dtdot[0] = dt_thth * thd + dt_thph * phd;
  out.dtdot[1] = dt_thph * thd + dt_phph * phd;
  out.w[0] = Vector3d(-s * sp, s * cp, 0.0);
  out.w[1] = Vector3d(-cp * sa, -sp * sa, omc);
  out.wdot[0] = dw_th_ph * phd;
  out.wdot[1] = dw_ph_th * thd + dw_ph_ph * phd;
}

// Bend vector (u, v) = theta (cos phi, sin phi): the segment turns by the rotation vector
// phi = s (-v, u, 0) (the axis Rz(phi) e_y of 4.2.1 times theta s), so with z = s^2 (u^2 + v^2)
// and S_m = S_m(z) (rotation_series.hpp):
//   R = I + S1 [phi]x + S2 [phi]x^2,  t = L int_0^s R e_z = L [s^2 S2 u, s^2 S2 v, s S1],
//   w_a = J_l(phi) dphi/dq_a with J_l = I + S2 [phi]x + S3 [phi]x^2 (spatial angular velocity):
//   w_u = [-s^3 S3 u v, s - s^3 S3 v^2, -s^2 S2 v],  w_v = [-s + s^3 S3 u^2, s^3 S3 u v, s^2 S2 u].
// Every entry is a polynomial in (u, v) times functions of z, and dz/dq = 2 s^2 (u, v), so
// the partials below are exact and smooth through straight (z = 0), where theta-phi is singular.
void local_bend_vector(double L, double s, double u, double v, double ud, double vd, SegmentLocal& out) noexcept {
  const double s2 = s * s, s3 = s2 * s, s4 = s2 * s2;
  const double uu = u * u, vv = v * v, uv = u * v;
  const double z = s2 * (uu + vv);
  const RotationSeries f = rotation_series(z);
  const double zd = 2.0 * s2 * (u * ud + v * vd);  // dz/dt
  const double A = f.s1, B = f.s2, C = f.s3;
  const double Ap = f.d1, Bp = f.d2;
  const double Bd = Bp * zd, Cd = f.d3 * zd, Apd = f.dd1 * zd, Bpd = f.dd2 * zd;  // d/dt of S2, S3, S1', S2'
  const double uvd = ud * v + u * vd;                                             // d/dt (u v)

  const double Bs2 = B * s2, As = A * s;
  out.R << 1.0 - Bs2 * uu, -Bs2 * uv, As * u, -Bs2 * uv, 1.0 - Bs2 * vv, As * v, -As * u, -As * v, 1.0 - B * z;
  out.t = Vector3d(L * Bs2 * u, L * Bs2 * v, L * As);
  // dt/du = L [s^2 S2 + 2 s^4 u^2 S2', 2 s^4 u v S2', 2 s^3 u S1'], dt/dv by symmetry.
  const double k4 = 2.0 * s4 * Bp, k3 = 2.0 * s3 * Ap;
  out.dt[0] = Vector3d(L * (Bs2 + k4 * uu), L * k4 * uv, L * k3 * u);
  out.dt[1] = Vector3d(L * k4 * uv, L * (Bs2 + k4 * vv), L * k3 * v);
  out.tdot = out.dt[0] * ud + out.dt[1] * vd;
  const double k4d = 2.0 * s4 * Bpd, k3d = 2.0 * s3 * Apd, Bds2 = Bd * s2;  // their rates
  const double xy_d = k4d * uv + k4 * uvd;                                  // d/dt (2 s^4 u v S2')
  out.dtdot[0] = Vector3d(L * (Bds2 + k4d * uu + 2.0 * k4 * u * ud), L * xy_d, L * (k3d * u + k3 * ud));
  out.dtdot[1] = Vector3d(L * xy_d, L * (Bds2 + k4d * vv + 2.0 * k4 * v * vd), L * (k3d * v + k3 * vd));
  const double Cs3 = C * s3, Cds3 = Cd * s3;
  out.w[0] = Vector3d(-Cs3 * uv, s - Cs3 * vv, -Bs2 * v);
  out.w[1] = Vector3d(-s + Cs3 * uu, Cs3 * uv, Bs2 * u);
  out.wdot[0] = Vector3d(-(Cds3 * uv + Cs3 * uvd), -(Cds3 * vv + 2.0 * Cs3 * v * vd), -(Bds2 * v + Bs2 * vd));
  out.wdot[1] = Vector3d(Cds3 * uu + 2.0 * Cs3 * u * ud, Cds3 * uv + Cs3 * uvd, Bds2 * u + Bs2 * ud);
}

}  // namespace teleop::model::spatial
