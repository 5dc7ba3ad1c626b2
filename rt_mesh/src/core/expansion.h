// Exact floating-point expansion arithmetic (internal to core): a real number
// held as a sum of doubles that do not overlap, in increasing magnitude
// (Priest 1991; Shewchuk, "Adaptive Precision Floating-Point Arithmetic and
// Fast Robust Geometric Predicates", 1997, §2). Written here from the
// published error-free transformations: two_sum, Dekker's split and
// two_product, the merge-then-accumulate expansion sum, and scaling by a
// double. Exact as long as nothing overflows or underflows, which for the
// predicates' degree-4 terms holds for every input of magnitude in
// [2^-140, 2^120] (every finite float32, subnormals included) and zero.
//
// Requires round-to-nearest double arithmetic without contraction into fused
// multiply-adds (predicates.cpp is compiled with -ffp-contract=off).
#pragma once

#include <cstddef>

namespace rtm::exact {

/// a + b = x + y exactly, x = fl(a + b) (Knuth's TwoSum: no precondition on order).
inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}

/// a - b = x + y exactly.
inline void two_diff(double a, double b, double& x, double& y) { two_sum(a, -b, x, y); }

/// Dekker's split: a = hi + lo, each with at most 26 significant bits.
inline void split(double a, double& hi, double& lo) {
  constexpr double kSplitter = 134217729.0;  // 2^27 + 1
  const double c = kSplitter * a;
  const double big = c - a;
  hi = c - big;
  lo = a - hi;
}

/// a * b = x + y exactly, x = fl(a * b) (Dekker / Veltkamp).
inline void two_product(double a, double b, double& x, double& y) {
  x = a * b;
  double ah, al, bh, bl;
  split(a, ah, al);
  split(b, bh, bl);
  const double e1 = x - ah * bh;
  const double e2 = e1 - al * bh;
  const double e3 = e2 - ah * bl;
  y = al * bl - e3;
}

/// h = e + f. e (elen terms) and f (flen terms) are nonoverlapping and in
/// increasing magnitude; so is h, with zeros dropped. h must hold elen + flen
/// terms and may not alias e or f. Returns h's length. The merge by magnitude
/// followed by a running TwoSum is Shewchuk's Theorem 13 (with TwoSum in place
/// of FastTwoSum for the first pair).
inline int sum(int elen, const double* e, int flen, const double* f, double* h) {
  if (elen == 0 && flen == 0) return 0;
  auto mag = [](double v) { return v < 0 ? -v : v; };
  int i = 0, j = 0, n = 0;
  auto next = [&]() {
    if (j >= flen || (i < elen && mag(e[i]) < mag(f[j]))) return e[i++];
    return f[j++];
  };
  double q = next();
  while (i < elen || j < flen) {
    double x, y;
    two_sum(q, next(), x, y);
    if (y != 0) h[n++] = y;
    q = x;
  }
  if (q != 0 || n == 0) h[n++] = q;
  return n;
}

/// h = e * b, e nonoverlapping in increasing magnitude (Shewchuk's
/// Scale-Expansion with zero elimination). h holds 2 * elen terms, may not
/// alias e. Returns h's length.
inline int scale(int elen, const double* e, double b, double* h) {
  if (elen == 0) return 0;
  int n = 0;
  double q, lo;
  two_product(e[0], b, q, lo);
  if (lo != 0) h[n++] = lo;
  for (int i = 1; i < elen; ++i) {
    double p, plo, s, slo;
    two_product(e[i], b, p, plo);
    two_sum(q, plo, s, slo);
    if (slo != 0) h[n++] = slo;
    two_sum(p, s, q, slo);
    if (slo != 0) h[n++] = slo;
  }
  if (q != 0 || n == 0) h[n++] = q;
  return n;
}

/// h = e * f: the sum of e scaled by each term of f. h holds 2 * elen * flen
/// terms; `scratch` holds 4 * elen * flen. Returns h's length.
inline int product(int elen, const double* e, int flen, const double* f, double* h, double* scratch) {
  int n = 0;
  double* part = scratch;                   // 2 * elen
  double* acc = scratch + 2 * elen;         // running sum, ping-pong with h
  for (int k = 0; k < flen; ++k) {
    const int m = scale(elen, e, f[k], part);
    const int len = sum(n, h, m, part, acc);
    for (int t = 0; t < len; ++t) h[t] = acc[t];
    n = len;
  }
  return n;
}

/// The sign of an expansion: that of its largest term (terms do not overlap).
inline int sign(int n, const double* e) {
  if (n == 0) return 0;
  const double top = e[n - 1];
  return top > 0 ? 1 : (top < 0 ? -1 : 0);
}

}  // namespace rtm::exact
