#pragma once
/// \file
/// Internal: the nonzero columns of the general rows C_k x + D_k u <= d of a QP, so that the
/// interior point's products with a row (C x, C'l, the rank-one Hessian terms sigma c c') run
/// over its few nonzeros in fixed-size storage instead of through dynamic-size Eigen products
/// (the constrained family's attitude rows have 2 nonzeros of 9 and D = 0). The pattern of row i
/// is the union over the stages that have a row i, detected from the data on every solve (exact
/// zero tests: NaN counts as nonzero), so it is always correct.
#include <Eigen/Core>
#include <vector>

namespace ommpc::qp::detail {

template <int NX, int NU>
class RowPattern {
 public:
  void setup(int ngMax) {
    ngMax_ = ngMax;
    const auto m = static_cast<std::size_t>(ngMax);
    nc_.assign(m, 0);
    nd_.assign(m, 0);
    colC_.assign(m * NX, 0);
    colD_.assign(m * NU, 0);
  }

  /// Rows i < ng[k] of C[k] and D[k] (D only for k < N), stages 0..N.
  template <class MatC, class MatD>
  void detect(const MatC* C, const MatD* D, const int* ng, int N) {
    anyD_ = false;
    for (int i = 0; i < ngMax_; ++i) {
      Eigen::Matrix<double, 1, NX> sc = Eigen::Matrix<double, 1, NX>::Zero();
      Eigen::Matrix<double, 1, NU> sd = Eigen::Matrix<double, 1, NU>::Zero();
      for (int k = 0; k <= N; ++k) {
        if (i >= ng[k]) continue;
        sc += C[k].row(i).cwiseAbs();
        if (k < N) sd += D[k].row(i).cwiseAbs();
      }
      int n = 0;
      for (int j = 0; j < NX; ++j) {
        colC_[static_cast<std::size_t>(i) * NX + n] = j;
        n += !(sc[j] == 0.0);
      }
      nc_[static_cast<std::size_t>(i)] = n;
      n = 0;
      for (int j = 0; j < NU; ++j) {
        colD_[static_cast<std::size_t>(i) * NU + n] = j;
        n += !(sd[j] == 0.0);
      }
      nd_[static_cast<std::size_t>(i)] = n;
      anyD_ = anyD_ || n > 0;
    }
  }
  /// Some row has a nonzero D entry (else the rows leave R diagonal and S zero).
  bool anyD() const { return anyD_; }

  /// C.row(i) x and D.row(i) u.
  template <class MatC, class V>
  double dotC(const MatC& C, int i, const V& x) const {
    return dot(C, i, colsC(i), nC(i), x);
  }
  template <class MatD, class V>
  double dotD(const MatD& D, int i, const V& u) const {
    return dot(D, i, colsD(i), nD(i), u);
  }
  /// w += a C.row(i)' and w += a D.row(i)'.
  template <class MatC, class V>
  void addCt(const MatC& C, int i, double a, V& w) const {
    addT(C, i, colsC(i), nC(i), a, w);
  }
  template <class MatD, class V>
  void addDt(const MatD& D, int i, double a, V& w) const {
    addT(D, i, colsD(i), nD(i), a, w);
  }
  /// Q += s c c', R += s d d', S += s d c' for c = C.row(i)', d = D.row(i)' (over the nonzeros).
  template <class MatC, class MatQ>
  void addCC(const MatC& C, int i, double s, MatQ& Q) const {
    addOuter(C, colsC(i), nC(i), C, colsC(i), nC(i), i, s, Q);
  }
  template <class MatD, class MatR>
  void addDD(const MatD& D, int i, double s, MatR& R) const {
    addOuter(D, colsD(i), nD(i), D, colsD(i), nD(i), i, s, R);
  }
  template <class MatC, class MatD, class MatS>
  void addDC(const MatD& D, const MatC& C, int i, double s, MatS& S) const {
    addOuter(C, colsC(i), nC(i), D, colsD(i), nD(i), i, s, S);
  }

 private:
  const int* colsC(int i) const { return colC_.data() + static_cast<std::size_t>(i) * NX; }
  const int* colsD(int i) const { return colD_.data() + static_cast<std::size_t>(i) * NU; }
  int nC(int i) const { return nc_[static_cast<std::size_t>(i)]; }
  int nD(int i) const { return nd_[static_cast<std::size_t>(i)]; }
  // M.row(i) over its n nonzero columns c: the dot product with x, w += a M.row(i)', and
  // Out(r, c) += s M1(i, c) M2(i, r) over the nonzeros of both rows.
  template <class M, class V>
  static double dot(const M& A, int i, const int* c, int n, const V& x) {
    double v = 0.0;
    for (int t = 0; t < n; ++t) v += A(i, c[t]) * x[c[t]];
    return v;
  }
  template <class M, class V>
  static void addT(const M& A, int i, const int* c, int n, double a, V& w) {
    for (int t = 0; t < n; ++t) w[c[t]] += a * A(i, c[t]);
  }
  template <class M1, class M2, class Out>
  static void addOuter(const M1& A1, const int* c1, int n1, const M2& A2, const int* c2, int n2,
                       int i, double s, Out& O) {
    for (int a = 0; a < n1; ++a) {
      const double va = s * A1(i, c1[a]);
      for (int b = 0; b < n2; ++b) O(c2[b], c1[a]) += va * A2(i, c2[b]);
    }
  }
  int ngMax_ = 0;
  bool anyD_ = false;
  std::vector<int> nc_, nd_, colC_, colD_;
};

}  // namespace ommpc::qp::detail
