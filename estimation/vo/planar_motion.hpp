#pragma once
// Planar motion between two frames' level frames and its solvers.
//
// Convention: a floor point seen at frame k (level frame L_k) and at frame
// k+1 (L_{k+1}) satisfies  p_prev = R(dyaw) p_cur + t,  where (t, dyaw) is the
// motion of the body from k to k+1 expressed in L_k. This is the paper's
// equation 8 with the previous heading taken out (it is applied afterwards).
#include <span>

#include <Eigen/Core>

namespace estimation::vo {

struct PlanarMotion {
  double tx = 0.0, ty = 0.0, dyaw = 0.0;
};

// Paper, equation 11: the linear least-squares solution in (tx, ty, c, s)
// with c = cos(dyaw), s = sin(dyaw) not constrained to c^2 + s^2 = 1.
struct LinearMotion {
  double tx = 0.0, ty = 0.0, c = 1.0, s = 0.0;
};

// False when fewer than two points or the points coincide (degenerate).
bool solve_linear_ls(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                     LinearMotion& out);

// Levenberg-Marquardt on (tx, ty, dyaw) minimising sum |prev - R cur - t|^2,
// started from `init`. Returns the number of iterations taken (>= 0), or -1 on
// degenerate input.
int refine_lm(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
              const PlanarMotion& init, int max_iterations, double tolerance, PlanarMotion& out);

// Paper's solver: linear LS, then LM from its (normalised) rotation.
bool solve_linear_lm(std::span<const Eigen::Vector2d> prev, std::span<const Eigen::Vector2d> cur,
                     int max_iterations, double tolerance, PlanarMotion& out);

// Exact least-squares 2D rigid fit (Kabsch/Umeyama in the plane, no scale).
bool solve_rigid_closed_form(std::span<const Eigen::Vector2d> prev,
                             std::span<const Eigen::Vector2d> cur, PlanarMotion& out);

// Residual of one match under a motion: prev - (R cur + t).
Eigen::Vector2d motion_residual(const PlanarMotion& m, const Eigen::Vector2d& prev,
                                const Eigen::Vector2d& cur);

// The residuals of all matches, x and y in turn: out[2i], out[2i+1] (2 * prev.size() values).
void motion_residuals(const PlanarMotion& m, std::span<const Eigen::Vector2d> prev,
                      std::span<const Eigen::Vector2d> cur, double* out);

// RMS of the residual norms.
double rms_residual(const PlanarMotion& m, std::span<const Eigen::Vector2d> prev,
                    std::span<const Eigen::Vector2d> cur);

}  // namespace estimation::vo
