// UnrolledLdlt on its own (generator/emit/unrolled_ldlt.h), on small symmetric positive-definite
// patterns with structural zeros. The straight-line code it prints is run by a small interpreter of
// that code's grammar (`const S name = expr;` and `target = expr;`, expr a signed sum of products and
// quotients of names, array elements and S(literal)), which also counts the operations it evaluates.
// Checked for every pattern:
// - the code solves M x = r for random SPD M of that pattern to 1e-12 (relative residual), every name
//   defined once and before use;
// - the entries of L it computes are exactly the filled graph of the pivot order it reports (the
//   fill-path lemma, computed independently of the factorization): no term for a structural zero
//   that elimination in that order does not fill; trees and the biped's body-frame pattern get no
//   fill at all, a cycle of n the n − 3 entries any order fills;
// - each pivot has minimum degree in the elimination graph at its step;
// - the operation counts it reports for the factorization and the solve are those of the code.
#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "generator/emit/cse_printer.h"
#include "generator/emit/unrolled_ldlt.h"
#include "generator/symbolic/expr.h"

using bipedlqr::gen::CsePrinter;
using bipedlqr::gen::matrix_entry_name;
using bipedlqr::gen::OpCount;
using bipedlqr::gen::UnrolledLdlt;

namespace {

/// A symmetric sparsity pattern: the diagonal and the listed off-diagonal pairs are non-zero.
struct Pattern {
  const char* label;
  int n;
  std::vector<std::pair<int, int>> edges;
  int fill;  ///< entries of L that are structural zeros of M, in the minimum-degree order
};

std::vector<std::vector<bool>> nonzeros(const Pattern& pattern) {
  std::vector<std::vector<bool>> nz(pattern.n, std::vector<bool>(pattern.n, false));
  for (int i = 0; i < pattern.n; ++i) nz[i][i] = true;
  for (auto [i, j] : pattern.edges) nz[i][j] = nz[j][i] = true;
  return nz;
}

std::vector<Pattern> patterns() {
  std::vector<Pattern> p;
  p.push_back({"diagonal", 3, {}, 0});
  p.push_back({"dense", 4, {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}, 0});
  p.push_back({"star", 5, {{0, 1}, {0, 2}, {0, 3}, {0, 4}}, 0});
  p.push_back({"tree", 6, {{0, 1}, {1, 2}, {1, 3}, {3, 4}, {3, 5}}, 0});
  // The body-frame M of the five-link biped (bodies: stance shank 0, stance thigh 1, torso 2, swing
  // thigh 3, swing shank 4): non-zero along every path from the stance foot, zero between branches.
  p.push_back({"biped body frame", 5, {{0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {1, 4}, {3, 4}}, 0});
  p.push_back({"cycle", 6, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 5}, {5, 0}}, 3});
  // n > 10, where names take a separator (M1_11, not M111): a cycle 1…11 of 11 with a tail 0.
  std::vector<std::pair<int, int>> chain;
  for (int i = 0; i + 1 < 12; ++i) chain.push_back({i, i + 1});
  chain.push_back({1, 11});
  p.push_back({"12×12 cycle with a tail", 12, chain, 8});
  return p;
}

/// A random symmetric positive-definite matrix with exactly the pattern's non-zeros: diagonally
/// dominant, then scaled symmetrically over four decades so that it is not diagonally dominant.
std::vector<std::vector<double>> random_spd(const Pattern& pattern, std::mt19937& rng) {
  std::uniform_real_distribution<double> entry(-1.0, 1.0), margin(0.1, 1.0), decade(-2.0, 2.0);
  const int n = pattern.n;
  std::vector<std::vector<double>> m(n, std::vector<double>(n, 0.0));
  for (auto [i, j] : pattern.edges) {
    double v = entry(rng);
    if (std::abs(v) < 0.05) v = 0.5;  // keep every structural non-zero clearly non-zero
    m[i][j] = m[j][i] = v;
  }
  for (int i = 0; i < n; ++i) {
    double off = 0.0;
    for (int j = 0; j < n; ++j) off += std::abs(m[i][j]);
    m[i][i] = off + margin(rng);
  }
  std::vector<double> s(n);
  for (double& v : s) v = std::pow(10.0, decade(rng));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m[i][j] *= s[i] * s[j];
  return m;
}

/// Runs straight-line statements on a table of named values.
class Interpreter {
 public:
  std::map<std::string, double> values;
  OpCount ops;  ///< operations evaluated (unary minus counts as an addition, as OpCount does)

  void run(const std::string& code) {
    std::istringstream lines(code);
    for (std::string line; std::getline(lines, line);) {
      const auto first = line.find_first_not_of(' ');
      if (first == std::string::npos || line.compare(first, 2, "//") == 0) continue;
      statement(line.substr(first));
    }
  }

  void statement(const std::string& text) {
    text_ = text;
    at_ = 0;
    const bool declaration = text_.compare(0, 8, "const S ") == 0;
    if (declaration) at_ = 8;
    const std::string target = name();
    expect('=');
    const double v = expression();
    expect(';');
    skip_space();
    REQUIRE_MESSAGE(at_ == text_.size(), "trailing text in: " << text_);
    if (declaration) CHECK_MESSAGE(!values.count(target), target << " is defined twice");
    values[target] = v;
  }

 private:
  void skip_space() {
    while (at_ < text_.size() && text_[at_] == ' ') ++at_;
  }
  char peek() {
    skip_space();
    return at_ < text_.size() ? text_[at_] : '\0';
  }
  void expect(char c) {
    REQUIRE_MESSAGE(peek() == c, "expected '" << c << "' at " << at_ << " in: " << text_);
    ++at_;
  }
  // An identifier, with its subscript if it has one ("x[3]" is one name).
  std::string name() {
    skip_space();
    const size_t begin = at_;
    while (at_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[at_])) || text_[at_] == '_')) ++at_;
    if (at_ < text_.size() && text_[at_] == '[') at_ = text_.find(']', at_) + 1;
    REQUIRE_MESSAGE(at_ > begin, "expected a name at " << begin << " in: " << text_);
    return text_.substr(begin, at_ - begin);
  }
  double factor() {
    const std::string n = name();
    if (n == "S") {  // S(literal)
      expect('(');
      size_t used = 0;
      const double v = std::stod(text_.substr(at_), &used);
      at_ += used;
      expect(')');
      return v;
    }
    const auto it = values.find(n);
    REQUIRE_MESSAGE(it != values.end(), n << " is read before it is defined, in: " << text_);
    return it->second;
  }
  double term() {
    double v = factor();
    for (char c = peek(); c == '*' || c == '/'; c = peek()) {
      ++at_;
      const double f = factor();
      if (c == '*') {
        v *= f;
        ++ops.mul;
      } else {
        v /= f;
        ++ops.div;
      }
    }
    return v;
  }
  double expression() {
    double v = 0.0;
    if (peek() == '-') {
      ++at_;
      v = -term();
      ++ops.add;
    } else {
      v = term();
    }
    for (char c = peek(); c == '+' || c == '-'; c = peek()) {
      ++at_;
      v += c == '+' ? term() : -term();
      ++ops.add;
    }
    return v;
  }

  std::string text_;
  size_t at_ = 0;
};

/// ‖M x − r‖∞ / (‖M‖∞ ‖x‖∞).
double relative_residual(const std::vector<std::vector<double>>& m, const std::vector<double>& x,
                         const std::vector<double>& r) {
  const size_t n = x.size();
  double residual = 0.0, m_norm = 0.0, x_norm = 0.0;
  for (size_t i = 0; i < n; ++i) {
    double mx = 0.0, row = 0.0;
    for (size_t j = 0; j < n; ++j) mx += m[i][j] * x[j], row += std::abs(m[i][j]);
    residual = std::max(residual, std::abs(mx - r[i]));
    m_norm = std::max(m_norm, row);
    x_norm = std::max(x_norm, std::abs(x[i]));
  }
  return residual / (m_norm * x_norm);
}

/// x[0…n−1] as the interpreter left them.
std::vector<double> solution(const Interpreter& run, int n) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(run.values.at("x[" + std::to_string(i) + "]"));
  return x;
}

void check_same(const OpCount& reported, const OpCount& counted) {
  CHECK(reported.add == counted.add);
  CHECK(reported.mul == counted.mul);
  CHECK(reported.div == counted.div);
  CHECK(reported.call == counted.call);
}

/// The unordered pairs {i, j} whose L entry the factorization in `order` makes non-zero: by the
/// fill-path lemma (Rose, Tarjan and Lueker 1976), those joined by a path in the graph of M whose
/// inner vertices are all eliminated before both i and j.
std::set<std::pair<int, int>> filled_graph(const std::vector<std::vector<bool>>& nz, const std::vector<int>& order) {
  const int n = static_cast<int>(nz.size());
  std::vector<int> position(n);
  for (int p = 0; p < n; ++p) position[order[p]] = p;
  std::set<std::pair<int, int>> filled;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const int bound = std::min(position[i], position[j]);
      std::vector<bool> seen(n, false);
      std::vector<int> stack{i};
      seen[i] = true;
      bool reached = false;
      while (!stack.empty() && !reached) {
        const int v = stack.back();
        stack.pop_back();
        for (int w = 0; w < n && !reached; ++w) {
          if (w == v || !nz[v][w] || seen[w]) continue;
          if (w == j) reached = true;
          if (position[w] < bound) seen[w] = true, stack.push_back(w);
        }
      }
      if (reached) filled.insert({i, j});
    }
  return filled;
}

/// The matrix indices (i, j) of every `const S L<ij> = ...;` in code, as an unordered pair.
std::set<std::pair<int, int>> computed_l_entries(const std::string& code, int n) {
  std::set<std::pair<int, int>> entries;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j && code.find("const S " + matrix_entry_name("L", i, j, n) + " = ") != std::string::npos)
        entries.insert({std::min(i, j), std::max(i, j)});
  return entries;
}

}  // namespace

TEST_CASE("UnrolledLdlt: the printed code solves M x = r, with the fill of its pivot order and its reported counts") {
  std::mt19937 rng(20101);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (const Pattern& pattern : patterns()) {
    CAPTURE(pattern.label);
    const int n = pattern.n;
    const std::vector<std::vector<bool>> nz = nonzeros(pattern);
    UnrolledLdlt ldlt(
        n, [n](int i, int j) { return matrix_entry_name("M", i, j, n); }, [&nz](int i, int j) { return !nz[i][j]; });
    bipedlqr::gen::sym::Pool pool;
    CsePrinter pr(pool, {}, "  ");
    ldlt.factor(pr);
    const std::vector<int>& order = ldlt.pivot_order();

    // The pivot order: a permutation, each pivot of minimum degree when it is eliminated.
    std::vector<int> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < n; ++i) REQUIRE(sorted[i] == i);
    std::vector<std::set<int>> graph(n);
    for (auto [i, j] : pattern.edges) graph[i].insert(j), graph[j].insert(i);
    std::vector<bool> eliminated(n, false);
    for (int v : order) {
      for (int w = 0; w < n; ++w)
        if (!eliminated[w]) CHECK(graph[v].size() <= graph[w].size());
      for (int a : graph[v])
        for (int b : graph[v])
          if (a != b) graph[a].insert(b);
      for (int a : graph[v]) graph[a].erase(v);
      eliminated[v] = true;
    }

    // L: exactly the filled graph of that order, with as many fill-in entries as the pattern expects.
    const std::set<std::pair<int, int>> l_entries = computed_l_entries(pr.code(), n);
    const std::set<std::pair<int, int>> filled = filled_graph(nz, order);
    CHECK(l_entries == filled);
    CHECK(l_entries.size() == pattern.edges.size() + static_cast<size_t>(pattern.fill));

    std::vector<std::string> rhs, target, ref;
    for (int i = 0; i < n; ++i) {
      rhs.push_back("r[" + std::to_string(i) + "]");
      target.push_back("x[" + std::to_string(i) + "]");
      ref.push_back("x[" + std::to_string(i) + "]");
    }
    const auto [solve_lines, solve_ops] = ldlt.solve(rhs, target, ref, "y");
    std::string solve_code;
    for (const std::string& l : solve_lines) solve_code += l + "\n";

    for (int trial = 0; trial < 20; ++trial) {
      CAPTURE(trial);
      const std::vector<std::vector<double>> m = random_spd(pattern, rng);
      std::vector<double> r(n);
      for (double& v : r) v = uniform(rng);
      Interpreter run;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j <= i; ++j)
          if (nz[i][j]) run.values[matrix_entry_name("M", i, j, n)] = m[i][j];
        run.values["r[" + std::to_string(i) + "]"] = r[i];
      }
      run.run(pr.code());
      if (trial == 0) check_same(pr.ops(), run.ops);
      run.ops = OpCount{};
      run.run(solve_code);
      if (trial == 0) check_same(solve_ops, run.ops);
      CHECK(relative_residual(m, solution(run, n), r) <= 1e-12);
    }
  }
}

TEST_CASE("UnrolledLdlt: structurally zero right-hand side entries") {
  // The star with its hub at 0: a zero at a leaf drops that leaf's forward substitution term, and an
  // all-zero right-hand side gives x = 0 without an operation.
  const Pattern star{"star", 5, {{0, 1}, {0, 2}, {0, 3}, {0, 4}}, 0};
  const int n = star.n;
  const std::vector<std::vector<bool>> nz = nonzeros(star);
  UnrolledLdlt ldlt(
      n, [n](int i, int j) { return matrix_entry_name("M", i, j, n); }, [&nz](int i, int j) { return !nz[i][j]; });
  bipedlqr::gen::sym::Pool pool;
  CsePrinter pr(pool, {}, "  ");
  ldlt.factor(pr);
  std::vector<std::string> target, ref;
  for (int i = 0; i < n; ++i) target.push_back("x[" + std::to_string(i) + "]"), ref.push_back(target.back());

  std::mt19937 rng(7);
  const std::vector<std::vector<double>> m = random_spd(star, rng);
  const std::vector<double> r{0.3, 0.0, -0.7, 0.0, 1.1};
  std::vector<std::string> rhs(n);
  for (int i = 0; i < n; ++i)
    if (r[i] != 0.0) rhs[i] = "r[" + std::to_string(i) + "]";
  const auto [lines, ops] = ldlt.solve(rhs, target, ref, "y");
  std::string code;
  for (const std::string& l : lines) code += l + "\n";
  CHECK(code.find("r[1]") == std::string::npos);
  CHECK(code.find("r[3]") == std::string::npos);
  Interpreter run;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j)
      if (nz[i][j]) run.values[matrix_entry_name("M", i, j, n)] = m[i][j];
    if (!rhs[i].empty()) run.values[rhs[i]] = r[i];
  }
  run.run(pr.code());
  run.ops = OpCount{};
  run.run(code);
  check_same(ops, run.ops);
  CHECK(relative_residual(m, solution(run, n), r) <= 1e-12);

  const auto [zero_lines, zero_ops] = ldlt.solve(std::vector<std::string>(n), target, ref, "y");
  CHECK(zero_ops.total() == 0);
  REQUIRE(zero_lines.size() == static_cast<size_t>(n));
  for (const std::string& l : zero_lines) CHECK(l.find(" = S(0);") != std::string::npos);
}
