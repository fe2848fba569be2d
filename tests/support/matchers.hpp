// Catch2 matchers for the invariants of a dynamic model, on dense Eigen matrices and vectors.
//
//   CHECK_THAT(B, IsSymmetric(1e-14));
//   CHECK_THAT(B, IsPositiveDefinite());
//   CHECK_THAT(B_dot - 2 * C, IsSkewSymmetric(1e-8));
//   CHECK_THAT(B_generated, IsApproxRel(B_oracle, 1e-10));
//
// All norms are Frobenius norms; a relative tolerance is relative to the norm of the matrix
// under test (or of the expected one), floored by an absolute `tiny` so that exact zeros
// compare without dividing by zero. On failure the description prints the matrices at full
// precision (%.17g) and the worst entry.
#pragma once

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include <algorithm>
#include <sstream>
#include <string>

namespace ars::test {

// Full-precision printing of a matrix, one row per line.
inline std::string to_string(const Eigen::MatrixXd& A) {
  static const Eigen::IOFormat kFormat(Eigen::FullPrecision, 0, ", ", "\n", "  [", "]");
  std::ostringstream out;
  out << A.format(kFormat);
  return out.str();
}

// "entry (i, j) = value": the entry of largest magnitude of A.
inline std::string worst_entry(const Eigen::MatrixXd& A) {
  Eigen::Index i = 0, j = 0;
  const double value = A.size() ? A.cwiseAbs().maxCoeff(&i, &j) : 0.0;
  std::ostringstream out;
  out.precision(3);
  out << "largest at (" << i << ", " << j << "): " << value;
  return out.str();
}

// ||A - A^T|| <= tol * max(||A||, tiny).
class IsSymmetricMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  IsSymmetricMatcher(double tol, double tiny) : tol_(tol), tiny_(tiny) {}
  bool match(const Eigen::MatrixXd& A) const override {
    if (A.rows() != A.cols()) return false;
    asym_ = A - A.transpose();
    return asym_.norm() <= tol_ * std::max(A.norm(), tiny_);
  }
  std::string describe() const override {
    std::ostringstream out;
    out << "is symmetric to " << tol_ << " relative; A - A^T =\n"
        << to_string(asym_) << "\n"
        << worst_entry(asym_);
    return out.str();
  }

 private:
  double tol_, tiny_;
  mutable Eigen::MatrixXd asym_;
};
inline IsSymmetricMatcher IsSymmetric(double tol = 0.0, double tiny = 1e-300) {
  return {tol, tiny};
}

// ||A + A^T|| <= tol * max(||A||, tiny): the symmetric part is negligible.
class IsSkewSymmetricMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  IsSkewSymmetricMatcher(double tol, double tiny) : tol_(tol), tiny_(tiny) {}
  bool match(const Eigen::MatrixXd& A) const override {
    if (A.rows() != A.cols()) return false;
    sym_ = A + A.transpose();
    norm_ = A.norm();
    return sym_.norm() <= tol_ * std::max(norm_, tiny_);
  }
  std::string describe() const override {
    std::ostringstream out;
    out << "is skew-symmetric to " << tol_ << " relative (||A|| = " << norm_
        << ", ||A + A^T|| = " << sym_.norm() << "); A + A^T =\n"
        << to_string(sym_) << "\n"
        << worst_entry(sym_);
    return out.str();
  }

 private:
  double tol_, tiny_;
  mutable Eigen::MatrixXd sym_;
  mutable double norm_ = 0.0;
};
inline IsSkewSymmetricMatcher IsSkewSymmetric(double tol, double tiny = 1e-300) {
  return {tol, tiny};
}

// A Cholesky factorisation succeeds and the smallest eigenvalue (of the symmetric part) is
// positive; the description prints the eigenvalues.
class IsPositiveDefiniteMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  bool match(const Eigen::MatrixXd& A) const override {
    if (A.rows() != A.cols() || A.size() == 0) return false;
    const Eigen::MatrixXd S = 0.5 * (A + A.transpose());
    eigenvalues_ =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues();
    return Eigen::LLT<Eigen::MatrixXd>(S).info() == Eigen::Success && eigenvalues_.minCoeff() > 0.0;
  }
  std::string describe() const override {
    return "is positive definite; eigenvalues:\n" + to_string(eigenvalues_.transpose());
  }

 private:
  mutable Eigen::VectorXd eigenvalues_;
};
inline IsPositiveDefiniteMatcher IsPositiveDefinite() { return {}; }

// Positive semidefinite: the smallest eigenvalue >= -tol * max(||A||, tiny). For mass matrices
// at an exact singularity (pitch = +-90 deg), where B loses rank.
class IsPositiveSemidefiniteMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  explicit IsPositiveSemidefiniteMatcher(double tol) : tol_(tol) {}
  bool match(const Eigen::MatrixXd& A) const override {
    if (A.rows() != A.cols() || A.size() == 0) return false;
    const Eigen::MatrixXd S = 0.5 * (A + A.transpose());
    eigenvalues_ =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues();
    return eigenvalues_.minCoeff() >= -tol_ * S.norm();
  }
  std::string describe() const override {
    std::ostringstream out;
    out << "is positive semidefinite to " << tol_ << " relative; eigenvalues:\n"
        << to_string(eigenvalues_.transpose());
    return out.str();
  }

 private:
  double tol_;
  mutable Eigen::VectorXd eigenvalues_;
};
inline IsPositiveSemidefiniteMatcher IsPositiveSemidefinite(double tol) {
  return IsPositiveSemidefiniteMatcher(tol);
}

// Norm-wise relative closeness: ||A - E|| <= rel_tol * max(||E||, tiny), E the expected value.
class IsApproxRelMatcher : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  IsApproxRelMatcher(Eigen::MatrixXd expected, double rel_tol, double tiny)
      : expected_(std::move(expected)), rel_tol_(rel_tol), tiny_(tiny) {}
  bool match(const Eigen::MatrixXd& A) const override {
    if (A.rows() != expected_.rows() || A.cols() != expected_.cols()) {
      sizes_differ_ = true;
      return false;
    }
    actual_ = A;
    diff_ = A - expected_;
    relative_ = diff_.norm() / std::max(expected_.norm(), tiny_);
    return relative_ <= rel_tol_;
  }
  std::string describe() const override {
    std::ostringstream out;
    if (sizes_differ_) {
      out << "has the size " << expected_.rows() << "x" << expected_.cols() << " of the expected";
      return out.str();
    }
    out << "\n"
        << to_string(actual_) << "\nis within " << rel_tol_ << " relative (found " << relative_
        << ") of\n"
        << to_string(expected_) << "\ndifference =\n"
        << to_string(diff_) << "\n"
        << worst_entry(diff_);
    return out.str();
  }
  double relative_error() const { return relative_; }

 private:
  Eigen::MatrixXd expected_;
  double rel_tol_, tiny_;
  mutable Eigen::MatrixXd actual_, diff_;
  mutable double relative_ = 0.0;
  mutable bool sizes_differ_ = false;
};
inline IsApproxRelMatcher IsApproxRel(const Eigen::MatrixXd& expected, double rel_tol,
                                      double tiny = 1e-14) {
  return {expected, rel_tol, tiny};
}

// The norm-wise relative difference ||A - E|| / max(||E||, tiny), for reporting maxima.
inline double relative_difference(const Eigen::MatrixXd& A, const Eigen::MatrixXd& expected,
                                  double tiny = 1e-14) {
  return (A - expected).norm() / std::max(expected.norm(), tiny);
}

}  // namespace ars::test
