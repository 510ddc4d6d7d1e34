#include "pose/p3p.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace focustune::pose {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// Adjugate of a 3x3 matrix: rows are cross products of the columns (adj(A) A = det(A) I).
Matrix3d adjugate(const Matrix3d& a) {
  Matrix3d r;
  r.row(0) = a.col(1).cross(a.col(2)).transpose();
  r.row(1) = a.col(2).cross(a.col(0)).transpose();
  r.row(2) = a.col(0).cross(a.col(1)).transpose();
  return r;
}

double eval_cubic(const double c[4], double x) { return ((c[3] * x + c[2]) * x + c[1]) * x + c[0]; }

// Real roots of c3 x^3 + c2 x^2 + c1 x + c0, closed form then Newton-polished on the original
// polynomial (the closed form loses digits when roots are clustered or large).
int real_cubic_roots(const double c[4], double roots[3]) {
  const double scale = std::max({std::abs(c[0]), std::abs(c[1]), std::abs(c[2]), std::abs(c[3])});
  if (!(scale > 0) || !std::isfinite(scale)) return 0;
  int n = 0;
  if (std::abs(c[3]) < 1e-12 * scale) {
    // Effectively quadratic: the pencil's degenerate member at infinity is no use to us.
    const double a = c[2], b = c[1], cc = c[0];
    if (std::abs(a) < 1e-12 * scale) {
      if (std::abs(b) > 0) roots[n++] = -cc / b;
    } else {
      const double d = b * b - 4 * a * cc;
      if (d >= 0) {
        const double q = -0.5 * (b + std::copysign(std::sqrt(d), b));
        roots[n++] = q / a;
        if (q != 0) roots[n++] = cc / q;
      }
    }
  } else {
    const double a = c[2] / c[3], b = c[1] / c[3], cc = c[0] / c[3];
    const double p = b - a * a / 3, q = 2 * a * a * a / 27 - a * b / 3 + cc;
    const double disc = q * q / 4 + p * p * p / 27;
    if (disc > 0) {
      const double s = std::sqrt(disc);
      roots[n++] = std::cbrt(-q / 2 + s) + std::cbrt(-q / 2 - s) - a / 3;
    } else if (p == 0) {
      roots[n++] = -a / 3;
    } else {
      const double m = 2 * std::sqrt(-p / 3);
      const double arg = std::clamp(3 * q / (p * m), -1.0, 1.0);
      const double th = std::acos(arg) / 3;
      for (int k = 0; k < 3; ++k) roots[n++] = m * std::cos(th - 2 * M_PI * k / 3) - a / 3;
    }
  }
  for (int k = 0; k < n; ++k) {
    for (int it = 0; it < 3; ++it) {
      const double f = eval_cubic(c, roots[k]);
      const double df = (3 * c[3] * roots[k] + 2 * c[2]) * roots[k] + c[1];
      if (df == 0) break;
      const double next = roots[k] - f / df;
      if (!std::isfinite(next) || std::abs(eval_cubic(c, next)) >= std::abs(f)) break;
      roots[k] = next;
    }
  }
  return n;
}

}  // namespace

int solve_p3p(const std::array<Vector3d, 3>& bearings_in, const std::array<Vector3d, 3>& x,
              std::array<CameraFromWorld, 4>* out) {
  std::array<Vector3d, 3> y;
  for (int i = 0; i < 3; ++i) {
    const double n = bearings_in[i].norm();
    if (!(n > 0) || !std::isfinite(n)) return 0;
    y[i] = bearings_in[i] / n;
  }
  const double b12 = y[0].dot(y[1]), b13 = y[0].dot(y[2]), b23 = y[1].dot(y[2]);
  const double a12 = (x[0] - x[1]).squaredNorm(), a13 = (x[0] - x[2]).squaredNorm(),
               a23 = (x[1] - x[2]).squaredNorm();
  const double amax = std::max({a12, a13, a23});
  if (!(amax > 0) || !std::isfinite(amax)) return 0;
  // Collinear world points: the rotation about their line is unobservable.
  const Vector3d d12 = x[0] - x[1], d13 = x[0] - x[2];
  const Vector3d nx = d12.cross(d13);
  if (!(nx.squaredNorm() > 1e-20 * a12 * a13)) return 0;

  // Quadratic forms L^T M_ij L = |l_i y_i - l_j y_j|^2 in the depth vector L.
  Matrix3d m12, m13, m23;
  m12 << 1, -b12, 0, -b12, 1, 0, 0, 0, 0;
  m13 << 1, 0, -b13, 0, 0, 0, -b13, 0, 1;
  m23 << 0, 0, 0, 0, 1, -b23, 0, -b23, 1;
  // Two homogeneous conics every solution lies on (the scale drops out), and the pencil
  // D1 + g D2, degenerate where det = 0: det(A + gB) = det A + g tr(adj(A) B) + g^2 tr(A adj(B)) + g^3 det B.
  const Matrix3d D1 = a23 * m12 - a12 * m23;
  const Matrix3d D2 = a23 * m13 - a13 * m23;
  const double c[4] = {D1.determinant(), (adjugate(D1) * D2).trace(), (D1 * adjugate(D2)).trace(),
                       D2.determinant()};
  double roots[3];
  const int nroots = real_cubic_roots(c, roots);

  // The degenerate member must be a pair of real planes: eigenvalues -, 0, + (sorted ascending).
  // Of the admissible roots, the best separated one factors most accurately.
  Matrix3d best_vectors = Matrix3d::Identity();
  Eigen::Vector3d best_values = Eigen::Vector3d::Zero();
  double best_quality = 0, best_g = 0;
  for (int k = 0; k < nroots; ++k) {
    if (!std::isfinite(roots[k])) continue;
    // The closed-form 3x3 solver is ~30% faster than the iterative one here; the eigenvalues are
    // well separated (-, 0, +) in all usable cases, and Gauss-Newton below restores full precision.
    Eigen::SelfAdjointEigenSolver<Matrix3d> es;
    es.computeDirect(D1 + roots[k] * D2);
    if (es.info() != Eigen::Success) continue;
    const Vector3d ev = es.eigenvalues();
    if (!(ev[0] < 0 && ev[2] > 0)) continue;
    const double quality = std::min(-ev[0], ev[2]) / (std::abs(ev[1]) + 1e-300);
    if (quality > best_quality) {
      best_quality = quality;
      best_vectors = es.eigenvectors();
      best_values = ev;
      best_g = roots[k];
    }
  }
  if (best_quality == 0) return 0;
  // D0 = D1 + gD2 vanishes on the solutions, so either conic finishes the job; near g = 0 the
  // degenerate member is almost D1 itself and D2 is the better-conditioned choice.
  const Matrix3d& D = std::abs(best_g) < 1 ? D2 : D1;
  const Vector3d e_neg = best_vectors.col(0), e_null = best_vectors.col(1), e_pos = best_vectors.col(2);
  const double sp = std::sqrt(best_values[2]), sn = std::sqrt(-best_values[0]);

  int count = 0;
  for (int sign = -1; sign <= 1; sign += 2) {
    // L^T D0 L = (sp e_pos.L)^2 - (sn e_neg.L)^2 = 0 on the plane normal to n.
    const Vector3d n = sp * e_pos + sign * sn * e_neg;
    const Vector3d u = e_null;
    const Vector3d v = n.cross(u).normalized();
    const double A = u.dot(D * u), B = u.dot(D * v), C = v.dot(D * v);
    const double disc = B * B - A * C;
    const double dscale = std::max({B * B, std::abs(A * C), 1e-300});
    if (disc < -1e-12 * dscale) continue;
    const double s = std::sqrt(std::max(disc, 0.0));
    // L = alpha u + beta v with A alpha^2 + 2 B alpha beta + C beta^2 = 0; divide by the larger
    // of A and C so the ratio stays bounded.
    Vector3d dirs[2];
    int ndirs = 0;
    if (std::abs(A) >= std::abs(C)) {
      if (A == 0) continue;
      const double q = -B - std::copysign(s, B);
      dirs[ndirs++] = (q / A) * u + v;
      if (q != 0) dirs[ndirs++] = (C / q) * u + v;
    } else {
      const double q = -B - std::copysign(s, B);
      dirs[ndirs++] = u + (q / C) * v;
      if (q != 0) dirs[ndirs++] = u + (A / q) * v;
    }
    if (disc <= 0) ndirs = std::min(ndirs, 1);  // a double root, counted once
    for (int k = 0; k < ndirs; ++k) {
      Vector3d L = dirs[k];
      if (L.sum() < 0) L = -L;
      if (!(L.minCoeff() > 0)) continue;
      const double q12 = L.dot(m12 * L);
      if (!(q12 > 0)) continue;
      L *= std::sqrt(a12 / q12);

      // Gauss-Newton on the three distance equations: the factorisation above loses digits when
      // the cubic's roots are close; a few steps bring the depths back to full precision.
      auto residual = [&](const Vector3d& l) {
        return Vector3d(l[0] * l[0] + l[1] * l[1] - 2 * b12 * l[0] * l[1] - a12,
                        l[0] * l[0] + l[2] * l[2] - 2 * b13 * l[0] * l[2] - a13,
                        l[1] * l[1] + l[2] * l[2] - 2 * b23 * l[1] * l[2] - a23);
      };
      Vector3d r = residual(L);
      for (int it = 0; it < 5 && r.squaredNorm() > 0; ++it) {
        Matrix3d J;
        J << 2 * (L[0] - b12 * L[1]), 2 * (L[1] - b12 * L[0]), 0,  //
            2 * (L[0] - b13 * L[2]), 0, 2 * (L[2] - b13 * L[0]),   //
            0, 2 * (L[1] - b23 * L[2]), 2 * (L[2] - b23 * L[1]);
        const double det = J.determinant();
        if (!(std::abs(det) > 1e-300)) break;
        const Vector3d next = L - J.inverse() * r;
        const Vector3d rn = residual(next);
        if (!(rn.squaredNorm() < r.squaredNorm())) break;
        L = next;
        r = rn;
      }
      if (!(L.minCoeff() > 0) || !L.allFinite()) continue;

      // Rigid motion from the three camera-frame points: the edge vectors and their normal map
      // onto the world ones, R = Y X^-1 (a rotation up to rounding, projected back onto SO(3)).
      const Vector3d c0 = L[0] * y[0], c1 = L[1] * y[1], c2 = L[2] * y[2];
      const Vector3d e12 = c0 - c1, e13 = c0 - c2;
      Matrix3d X, Y;
      X << d12, d13, nx;
      Y << e12, e13, e12.cross(e13);
      Matrix3d R = Y * X.inverse();
      if (!R.allFinite()) continue;
      R = Eigen::Quaterniond(R).normalized().toRotationMatrix();
      const Vector3d t = c0 - R * x[0];
      if (!t.allFinite()) continue;
      (*out)[count].R = R;
      (*out)[count].t = t;
      ++count;
      if (count == 4) return count;
    }
  }
  return count;
}

}  // namespace focustune::pose
