#include "generator/emit/kernel_emitter.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "generator/emit/trig_table.h"
#include "generator/symbolic/expr.h"

namespace bipedlqr::gen {

using sym::Expr;
using sym::Trig;
using sym::TrigPoly;

namespace {

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string quoted_list(const std::vector<std::string>& v) {
  std::vector<std::string> q;
  for (const auto& s : v) q.push_back("\"" + s + "\"");
  return q.empty() ? "\"\"" : join(q, ", ");
}

}  // namespace

std::string model_namespace(const LinkTable& table, const EmitOptions& opt) {
  return opt.model_namespace.empty() ? cpp_identifier(table.name) : opt.model_namespace;
}

namespace {

// The restriction of a support phase to the kernel's coordinates: locked joints become run-time
// angles with zero velocity; free joints stay coordinates without a motor.
struct KernelModel {
  const SupportPhase* phase = nullptr;
  int n = 0, m = 0;                     // kernel coordinates, inputs
  std::vector<int> coord;               // kernel coordinate → phase coordinate
  std::vector<int> kernel_of;           // phase coordinate → kernel coordinate or −1
  std::vector<int> lock_of;             // phase coordinate → lock-angle index or −1
  std::vector<int> input_coord;         // input k → kernel coordinate it drives
  std::vector<std::string> angle_text;  // phase coordinate → C++ spelling
  std::vector<double> subst_value;      // substitution for polynomial variables
  std::vector<bool> subst;
  std::vector<bool> locked_rate;  // the q̇, q̈ variables of locked joints (zero)
  bool symbolic_parameters = false;
  int num_lock = 0;
  // The body frame. A body is a group of links joined by locked joints; body k is the one whose
  // inner joint is kernel coordinate k, so its absolute angle is φ_k = Σ_j T_kj q_j plus the locked
  // angles on its way (T_kj = 1 when coordinate j is on the path from the stance foot to body k,
  // else 0; T is unimodular) and q̇_k = ω_k − ω_inner. body_parent[k] is the body inward of body k
  // (−1: the ground).
  std::vector<int> body_parent;
  std::vector<std::vector<int>> body_children;
  std::vector<int> body_order;          // parents before children
  std::vector<std::string> body_links;  // the links of each body, for comments
};

class FunctionBuilder {
 public:
  FunctionBuilder(const KernelModel& km) : km_(km), trig_(pool_, km.angle_text) {}

  sym::Pool& pool() { return pool_; }

  Expr symbol(const std::string& name, const std::string& text) {
    Expr e = pool_.symbol(name);
    text_[e->symbol] = text;
    return e;
  }
  Expr qd(int phase_i) {
    return symbol("qd:" + std::to_string(phase_i), "qd[" + std::to_string(km_.kernel_of[phase_i]) + "]");
  }
  Expr qdd(int phase_i) {
    return symbol("qdd:" + std::to_string(phase_i), "qdd[" + std::to_string(km_.kernel_of[phase_i]) + "]");
  }
  /// ω_k and α_k of body k (see KernelModel): begin() defines w<k> from q̇ (ω_k = ω_inner + q̇_k),
  /// and a<k> likewise from q̈ after define_alpha_from_qdd(), else the caller does (e.g. a solve).
  Expr omega(int k) {
    used_omega_.insert(k);
    return symbol("w:" + std::to_string(k), "w" + std::to_string(k));
  }
  Expr alpha(int k) {
    used_alpha_.insert(k);
    return symbol("a:" + std::to_string(k), "a" + std::to_string(k));
  }
  void define_alpha_from_qdd() { alpha_from_qdd_ = true; }

  /// The TrigPoly as an expression, grouped by trig factor or by monomial, whichever has fewer groups.
  Expr to_expr(const TrigPoly& p0) {
    TrigPoly p = p0.substitute(km_.subst_value, km_.subst);
    const PhaseVariables& V = km_.phase->vars;
    auto var_expr = [&](int v) -> Expr {
      if (v < V.num_params()) return symbol("p:" + std::to_string(v), "p[" + std::to_string(km_.num_lock + v) + "]");
      if (v < V.qdd(0)) return qd(v - V.qd(0));
      if (v < V.omega(0)) return qdd(v - V.qdd(0));
      const bool is_omega = v < V.alpha(0);
      const int k = km_.kernel_of[v - (is_omega ? V.omega(0) : V.alpha(0))];
      if (k < 0) throw std::logic_error("to_expr: the rate of a locked body");
      return is_omega ? omega(k) : alpha(k);
    };
    // Split each term into (trig factor, parameter monomial, motion monomial).
    struct Part {
      Expr trig, motion, coef;
    };
    std::vector<Part> parts;
    for (const auto& [k, c] : p.terms()) {
      std::vector<Expr> params{pool_.constant(c)}, motion;
      for (int v = 0; v < static_cast<int>(k.exps.size()); ++v)
        if (k.exps[v]) (v < V.num_params() ? params : motion).push_back(pool_.pow(var_expr(v), k.exps[v]));
      Expr t = k.trig == Trig::one ? pool_.one() : trig_.value(k.trig, k.combo);
      parts.push_back({t, pool_.mul(motion), pool_.mul(params)});
    }
    std::map<std::size_t, std::vector<const Part*>> by_trig, by_motion;
    for (const Part& pt : parts) {
      by_trig[pt.trig->id].push_back(&pt);
      by_motion[pt.motion->id].push_back(&pt);
    }
    const bool trig_first = by_trig.size() <= by_motion.size();
    std::vector<Expr> sum;
    for (const auto& [id, group] : trig_first ? by_trig : by_motion) {
      std::vector<Expr> inner;
      for (const Part* pt : group) inner.push_back(pool_.mul(pt->coef, trig_first ? pt->motion : pt->trig));
      Expr common = trig_first ? group.front()->trig : group.front()->motion;
      sum.push_back(pool_.mul(common, pool_.add(inner)));
    }
    return pool_.add(sum);
  }

  /// Starts the body: the trig table for everything registered so far, then the assignments.
  CsePrinter& begin() {
    std::map<int, std::string> text = text_;
    trig_.declare(text);
    printer_ = std::make_unique<CsePrinter>(pool_, text, "  ");
    trig_.emit(*printer_);
    emit_rates(used_omega_, "w", "qd");
    if (alpha_from_qdd_) emit_rates(used_alpha_, "a", "qdd");
    return *printer_;
  }
  CsePrinter& printer() { return *printer_; }

 private:
  // The body rates in use and their inner bodies': w<k> = w<inner> + qd[k] from the foot outward.
  void emit_rates(std::set<int> used, const std::string& name, const std::string& input) {
    for (int k : std::set<int>(used))
      for (int b = km_.body_parent[k]; b >= 0; b = km_.body_parent[b]) used.insert(b);
    for (int k : km_.body_order) {
      if (!used.count(k)) continue;
      const int b = km_.body_parent[k];
      printer_->line("const S " + name + std::to_string(k) + " = " + (b >= 0 ? name + std::to_string(b) + " + " : "") +
                         input + "[" + std::to_string(k) + "];  // " + km_.body_links[k],
                     OpCount{b >= 0 ? 1 : 0, 0, 0, 0});
    }
  }

  std::set<int> used_omega_, used_alpha_;
  bool alpha_from_qdd_ = false;
  const KernelModel& km_;
  sym::Pool pool_;
  TrigTable trig_;
  std::map<int, std::string> text_;
  std::unique_ptr<CsePrinter> printer_;
};

// A sum of TrigPolys with signs. A term whose coefficient cancels to within the rounding of the
// parts that met in it (|sum| <= 1e-12 · Σ|part|) is dropped, as an exact cancellation would drop
// it; with the link parameters still symbols, coefficients are small dyadic numbers and cancel
// exactly, so this only matters for link positions given as numbers.
class TermSum {
 public:
  explicit TermSum(const sym::TrigSpace& s) : space_(&s) {}
  void add(const TrigPoly& p, double sign) {
    for (const auto& [k, c] : p.terms()) {
      auto& e = acc_[k];
      e.first += sign * c;
      e.second += std::abs(c);
    }
  }
  TrigPoly result() const {
    TrigPoly r(*space_);
    for (const auto& [k, e] : acc_)
      if (std::abs(e.first) > 1e-12 * e.second) r.add_term(k, e.first);
    return r;
  }

 private:
  const sym::TrigSpace* space_;
  std::map<sym::TermKey, std::pair<double, double>> acc_;  // key → (sum, Σ|part|)
};

// The kernel's model in the body frame (see KernelModel): with φ = T q, ω = T q̇, α = T q̈,
//   M(q) = T⁻ᵀ D T⁻¹,  b_body(q, ω) = T⁻ᵀ b,  so that  T⁻ᵀ τ = M α + b_body.
// For bodies of one link each off-diagonal entry of M is a single K·cos(φ_g − φ_h) (zero between
// branches) and b_body_g = Σ_h K_gh sin(φ_g − φ_h) ω_h² + gravity, the form of thesis eq. 9–16,
// where in q every entry is a sum over the links beyond a joint. All of it is exact TrigPoly
// arithmetic on the derived model ((T⁻ᵀ f)_g = f_g − Σ_{c child of g} f_c; q̇_k = ω_k − ω_inner(k)).
class BodyFrame {
 public:
  BodyFrame(const SupportPhase& phase, const KernelModel& km) : phase_(phase), km_(km), S_(*phase.space) {
    const int n = km.n;
    const PhaseVariables& V = phase.vars;
    for (int k = 0; k < n; ++k) {
      const int b = km.body_parent[k];
      TrigPoly w = TrigPoly::variable(S_, V.omega(km.coord[k])), a = TrigPoly::variable(S_, V.alpha(km.coord[k]));
      if (b >= 0) {
        w -= TrigPoly::variable(S_, V.omega(km.coord[b]));
        a -= TrigPoly::variable(S_, V.alpha(km.coord[b]));
      }
      rate_w_.push_back(w);
      rate_a_.push_back(a);
    }
    const int pn = phase.n();
    auto with_children = [&](int g) {
      std::vector<std::pair<int, double>> v{{g, 1.0}};
      for (int c : km.body_children[g]) v.push_back({c, -1.0});
      return v;
    };
    for (int g = 0; g < n; ++g)
      for (int h = 0; h < n; ++h) {
        TermSum sum(S_);
        for (auto [i, si] : with_children(g))
          for (auto [j, sj] : with_children(h)) sum.add(phase.mass_matrix[km.coord[i] * pn + km.coord[j]], si * sj);
        M.push_back(sum.result());
      }
    std::vector<TrigPoly> bk;
    for (int i = 0; i < n; ++i) bk.push_back(kernel(phase.bias[km.coord[i]]));
    for (int g = 0; g < n; ++g) b.push_back(rates(force(bk, g)));
  }

  /// Locked joints' rates set to zero.
  TrigPoly kernel(const TrigPoly& p) const {
    return p.substitute(std::vector<double>(S_.num_vars, 0.0), km_.locked_rate);
  }
  /// q̇, q̈ replaced by the body rates ω, α.
  TrigPoly rates(const TrigPoly& p0) const {
    const PhaseVariables& V = phase_.vars;
    TermSum sum(S_);
    const TrigPoly p = kernel(p0);
    for (const auto& [key, c] : p.terms()) {
      sym::TermKey base = key;
      std::vector<std::pair<const TrigPoly*, int>> factors;
      for (int k = 0; k < km_.n; ++k) {
        const int pk = km_.coord[k];
        for (auto [var, lin] : {std::pair<int, const TrigPoly*>{V.qd(pk), &rate_w_[k]}, {V.qdd(pk), &rate_a_[k]}})
          if (base.exps[var]) {
            factors.push_back({lin, base.exps[var]});
            base.exps[var] = 0;
          }
      }
      TrigPoly t(S_);
      t.add_term(base, c);
      for (auto [lin, e] : factors)
        for (int r = 0; r < e; ++r) t = t * *lin;
      sum.add(t, 1.0);
    }
    return sum.result();
  }
  /// (T⁻ᵀ f)_g for a vector f over the kernel coordinates.
  TrigPoly force(const std::vector<TrigPoly>& f, int g) const {
    TermSum sum(S_);
    sum.add(f[g], 1.0);
    for (int c : km_.body_children[g]) sum.add(f[c], -1.0);
    return sum.result();
  }
  /// ∂p/∂φ_h = Σ_k (T⁻¹)_kh ∂p/∂q_k.
  TrigPoly diff_angle(const TrigPoly& p, int h) const {
    TermSum sum(S_);
    sum.add(p.diff_angle(km_.coord[h]), 1.0);
    for (int c : km_.body_children[h]) sum.add(p.diff_angle(km_.coord[c]), -1.0);
    return sum.result();
  }
  TrigPoly alpha(int k) const { return TrigPoly::variable(S_, phase_.vars.alpha(km_.coord[k])); }
  int omega_var(int k) const { return phase_.vars.omega(km_.coord[k]); }

  std::vector<TrigPoly> M;  ///< n×n row-major
  std::vector<TrigPoly> b;  ///< b_body, in ω

 private:
  const SupportPhase& phase_;
  const KernelModel& km_;
  const sym::TrigSpace& S_;
  std::vector<TrigPoly> rate_w_, rate_a_;  // q̇_k, q̈_k in ω, α
};

// The name of entry (i, j) of an n×n matrix: M10, or M10_2 when n > 10.
std::string matrix_entry_name(const std::string& prefix, int i, int j, int n) {
  return prefix + std::to_string(i) + (n > 10 ? "_" : "") + std::to_string(j);
}

// Straight-line LDLᵀ of a symmetric positive-definite n×n matrix, P M Pᵀ = L diag(d) Lᵀ with L
// unit lower triangular, written out for the size and the structural zeros known at generation
// time: no loops, and nothing computed for an entry of L that is structurally zero. The pivot order
// P is minimum degree (ties: a pivot whose diagonal is still M_jj, then the lower index), which keeps
// the zeros of a tree's branches; names use the matrix's own indices: d<j>, inv_d<j>, L<ij> (row i,
// column j of M), and Ld<ij> = L<ij>·d<j> where that is not simply the entry M<ij> itself.
class UnrolledLdlt {
 public:
  /// entry(i, j) for i >= j spells M_ij; zero(i, j) says it is structurally zero.
  UnrolledLdlt(int n, std::function<std::string(int, int)> entry, std::function<bool(int, int)> zero)
      : n_(n),
        entry_(std::move(entry)),
        zero_(std::move(zero)),
        nz_(n, std::vector<bool>(n, false)),
        ld_(n, std::vector<std::string>(n)) {}

  void factor(CsePrinter& pr) {
    order_pivots();
    std::string order;
    for (int r = 0; r < n_; ++r) order += (r ? ", " : "") + std::to_string(order_[r]);
    pr.line("// P M Pᵀ = L diag(d) Lᵀ, straight-line; pivot order " + order + ".");
    for (int c = 0; c < n_; ++c) {
      const int j = order_[c];
      std::string dj = entry_(j, j);
      OpCount ops;
      for (int k = 0; k < c; ++k)
        if (nz_[c][k]) {
          dj += " - " + l_name(c, k) + "*" + ld_[c][k];
          ++ops.add, ++ops.mul;
        }
      pr.line("const S d" + std::to_string(j) + " = " + dj + ";", ops);
      pr.line("const S inv_d" + std::to_string(j) + " = S(1)/d" + std::to_string(j) + ";", OpCount{0, 0, 1, 0});
      for (int r = c + 1; r < n_; ++r) {
        const int i = order_[r];
        std::string s = zero_at(r, c) ? "" : entry_(std::max(i, j), std::min(i, j));
        OpCount o;
        for (int k = 0; k < c; ++k)
          if (nz_[r][k] && nz_[c][k]) {
            s += (s.empty() ? "-" : " - ") + l_name(r, k) + "*" + ld_[c][k];
            ++o.add, ++o.mul;
          }
        if (s.empty()) continue;  // stays a structural zero
        nz_[r][c] = true;
        if (o.add > 0) {
          ld_[r][c] = name("Ld", i, j);
          pr.line("const S " + ld_[r][c] + " = " + s + ";", o);
        } else {
          ld_[r][c] = s;
        }
        pr.line("const S " + l_name(r, c) + " = " + ld_[r][c] + "*inv_d" + std::to_string(j) + ";",
                OpCount{0, 1, 0, 0});
      }
    }
  }

  /// Lines solving M x = r with the factor: r[i] spells r_i ("" for a structural zero), x_i is
  /// written as `target[i] = ...;` and read back as ref[i]; intermediates are const S <tmp><i>.
  std::pair<std::vector<std::string>, OpCount> solve(const std::vector<std::string>& r,
                                                     const std::vector<std::string>& target,
                                                     const std::vector<std::string>& ref,
                                                     const std::string& tmp) const {
    std::vector<std::string> lines, y(n_), x(n_);  // by pivot position
    OpCount ops;
    for (int p = 0; p < n_; ++p) {  // L y = P r
      const int i = order_[p];
      std::string s = r[i];
      int terms = 0;
      for (int k = 0; k < p; ++k)
        if (nz_[p][k] && !y[k].empty()) {
          s += (s.empty() ? "-" : " - ") + l_name(p, k) + "*" + y[k];
          ++ops.add, ++ops.mul, ++terms;
        }
      if (terms == 0) {
        y[p] = s;
        continue;
      }
      y[p] = tmp + std::to_string(i);
      lines.push_back("const S " + y[p] + " = " + s + ";");
    }
    for (int p = n_ - 1; p >= 0; --p) {  // Lᵀ P x = diag(d)⁻¹ y
      const int i = order_[p];
      std::string s;
      if (!y[p].empty()) {
        s = y[p] + "*inv_d" + std::to_string(i);
        ++ops.mul;
      }
      for (int k = p + 1; k < n_; ++k)
        if (nz_[k][p] && !x[k].empty()) {
          s += (s.empty() ? "-" : " - ") + l_name(k, p) + "*" + x[k];
          ++ops.add, ++ops.mul;
        }
      lines.push_back(target[i] + " = " + (s.empty() ? "S(0)" : s) + ";");
      if (!s.empty()) x[p] = ref[i];
    }
    return {lines, ops};
  }

 private:
  std::string name(const std::string& prefix, int i, int j) const { return matrix_entry_name(prefix, i, j, n_); }
  std::string l_name(int r, int c) const { return name("L", order_[r], order_[c]); }  // by pivot positions
  bool zero_at(int r, int c) const {
    const int i = order_[r], j = order_[c];
    return zero_(std::max(i, j), std::min(i, j));
  }
  // Minimum degree on the graph of the non-zeros, with the fill-in of each elimination. Among pivots
  // of equal degree, one whose diagonal no earlier pivot has updated comes first: its d is M_jj
  // itself, so it starts no chain of dependent divisions (and inv_d is a compile-time constant when
  // M_jj is, as on the body-frame diagonal); then the lower index.
  void order_pivots() {
    std::vector<std::set<int>> adj(n_);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < i; ++j)
        if (!zero_(i, j)) adj[i].insert(j), adj[j].insert(i);
    std::vector<bool> done(n_, false), updated(n_, false);
    order_.clear();
    for (int step = 0; step < n_; ++step) {
      int best = -1;
      for (int v = 0; v < n_; ++v) {
        if (done[v]) continue;
        if (best < 0 || adj[v].size() < adj[best].size() ||
            (adj[v].size() == adj[best].size() && updated[best] && !updated[v]))
          best = v;
      }
      for (int a : adj[best])
        for (int b : adj[best])
          if (a != b) adj[a].insert(b);
      for (int a : adj[best]) adj[a].erase(best), updated[a] = true;
      done[best] = true;
      order_.push_back(best);
    }
  }

  int n_;
  std::function<std::string(int, int)> entry_;
  std::function<bool(int, int)> zero_;
  std::vector<int> order_;                    // pivot position → matrix index
  std::vector<std::vector<bool>> nz_;         // by pivot positions: L non-zero (row > column)
  std::vector<std::vector<std::string>> ld_;  // by pivot positions: spelling of L·d
};

bool identifier_char(char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; }

// Whether code calls sin( or cos( itself (not through sin_cos), and so needs `using std::sin/cos`.
bool calls_plain_trig(const std::string& code) {
  for (const char* f : {"sin(", "cos("})
    for (size_t at = code.find(f); at != std::string::npos; at = code.find(f, at + 1))
      if (at == 0 || !identifier_char(code[at - 1])) return true;
  return false;
}

// `(void)name;` for each `  const S name = ...;` at function scope whose name is not read again.
std::string unused_locals(const std::string& code) {
  const std::string text = "\n" + code;
  std::string out;
  const std::string decl = "\n  const S ";
  for (size_t pos = text.find(decl); pos != std::string::npos; pos = text.find(decl, pos + 1)) {
    const size_t b = pos + decl.size();
    size_t e = b;
    while (e < text.size() && identifier_char(text[e])) ++e;
    const std::string name = text.substr(b, e - b);
    bool read = false;
    for (size_t at = text.find(name, e); at != std::string::npos && !read; at = text.find(name, at + 1))
      read = !identifier_char(text[at - 1]) &&
             (at + name.size() >= text.size() || !identifier_char(text[at + name.size()]));
    if (!read) out += "  (void)" + name + ";\n";
  }
  return out;
}

struct Emitter {
  const LinkTable& table;
  const SupportPhase& phase;
  const VariantSpec& spec;
  const EmitOptions& opt;
  KernelModel km;
  std::ostringstream h, c;
  std::vector<EmittedFunction> functions;
  std::vector<std::string> param_names;

  // Phase-level derived polynomials restricted to the kernel.
  std::vector<std::vector<TrigPoly>> dD;  // dD[k][i*n+j], kernel indices
  std::string qsig, psig;                 // "const S* q" and ", const S* p" (or "")

  const TrigPoly& mass_poly(int i, int j) const { return phase.mass_matrix[km.coord[i] * phase.n() + km.coord[j]]; }
  const TrigPoly& bias_poly(int i) const { return phase.bias[km.coord[i]]; }

  void function(const std::string& doc, const std::string& signature, const std::string& name,
                const std::function<void(FunctionBuilder&)>& body) {
    FunctionBuilder fb(km);
    body(fb);
    const std::string& code = fb.printer().code();
    std::string text = code;
    // Silence unused inputs (e.g. q of a kernel that happens not to depend on it).
    std::string guards;
    for (const char* arg : {"q", "qd", "qdd", "u", "p", "tau"}) {
      std::string a = std::string("const S* ") + arg;
      if (signature.find(a + ",") == std::string::npos && signature.find(a + ")") == std::string::npos) continue;
      if (text.find(std::string(arg) + "[") == std::string::npos) guards += std::string("  (void)") + arg + ";\n";
    }
    // Silence function-scope locals that nothing reads (e.g. a body acceleration no column uses).
    text += unused_locals(text);
    h << "/// " << doc << "\n";
    h << "template <typename S>\n" << signature << ";\n\n";
    c << "template <typename S>\n" << signature << " {\n";
    if (calls_plain_trig(text)) c << "  using std::cos;\n  using std::sin;\n";
    c << guards << text << "}\n\n";
    functions.push_back({name, fb.printer().ops()});
    instantiations.push_back(signature);
  }
  std::vector<std::string> instantiations;

  void emit_all();
  void emit_reduced(const BodyFrame& bf);
};

// The reduced under-actuated model of a free variant (thesis eq. 23–25): with a = actuated and
// u = passive coordinates, X = D_uu⁻¹ D_ua and y = D_uu⁻¹ b_u (a flat LDLᵀ of D_uu, never a symbolic
// inverse), D̄ = D_aa − D_au X and b̄ = b_a − D_au y, so that τ_a = D̄ q̈_a + b̄ when τ_u = 0. Their
// Jacobians with respect to q_a and q̇_a follow by the product rule from the symbolic ∂D/∂q, ∂b/∂q
// and ∂b/∂q̇: ∂D̄ = ∂D_aa − ∂D_au X − Xᵀ∂D_ua + Xᵀ∂D_uu X, ∂b̄ = ∂b_a − ∂D_au y − Xᵀ∂b_u + Xᵀ∂D_uu y,
// ∂b̄/∂q̇ = ∂b_a/∂q̇ − Xᵀ ∂b_u/∂q̇.
void Emitter::emit_reduced(const BodyFrame& bf) {
  const int n = km.n, na = km.m, nu = n - na;
  std::vector<int> act = km.input_coord, pas;
  for (int i = 0; i < n; ++i)
    if (std::find(act.begin(), act.end(), i) == act.end()) pas.push_back(i);
  auto list = [](const std::vector<int>& v) {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s;
  };
  const std::string N = std::to_string(n), NA = std::to_string(na), NU = std::to_string(nu);
  const std::string P = km.num_lock > 0 || opt.symbolic_parameters ? ", const S* p" : "";
  function(
      "Reduced under-actuated model (thesis eq. 23–25) in the actuated coordinates input_coordinates, the "
      "passive ones (passive_coordinates) taken from q, q̇: Dbar (num_u×num_u), bbar (num_u), "
      "dDbar[k*num_u*num_u + i*num_u + j] = ∂Dbar_ij/∂q_a[k], dbbar_dq[i*num_u + k] = ∂bbar_i/∂q_a[k], "
      "dbbar_dqd[i*num_u + k] = ∂bbar_i/∂q̇_a[k]; τ_a = Dbar q̈_a + bbar when the passive torques are zero.",
      "void reduced_model(const S* q, const S* qd" + P + ", S* Dbar, S* bbar, S* dDbar, S* dbbar_dq, S* dbbar_dqd)",
      "reduced_model", [&](FunctionBuilder& fb) {
        std::vector<std::pair<std::string, Expr>> a;
        std::vector<bool> zero_D(n * n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            Expr e = fb.to_expr(mass_poly(i, j));
            zero_D[i * n + j] = e == fb.pool().zero();
            a.push_back({"D[" + std::to_string(i * n + j) + "]", e});
          }
        // b and its derivatives in the body rates ω (exact rewrite of q̇, see BodyFrame).
        for (int i = 0; i < n; ++i) a.push_back({"b[" + std::to_string(i) + "]", fb.to_expr(bf.rates(bias_poly(i)))});
        for (int k = 0; k < na; ++k)
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
              a.push_back({"dD[" + std::to_string((k * n + i) * n + j) + "]", fb.to_expr(dD[act[k]][i * n + j])});
        for (int k = 0; k < na; ++k)
          for (int i = 0; i < n; ++i) {
            a.push_back({"db[" + std::to_string(k * n + i) + "]",
                         fb.to_expr(bf.rates(bias_poly(i).diff_angle(km.coord[act[k]])))});
            a.push_back({"dbd[" + std::to_string(k * n + i) + "]",
                         fb.to_expr(bf.rates(bias_poly(i).diff_var(phase.vars.qd(km.coord[act[k]]))))});
          }
        CsePrinter& pr = fb.begin();
        pr.line("constexpr int act[" + NA + "] = {" + list(act) + "};  // actuated coordinates");
        pr.line("constexpr int pas[" + NU + "] = {" + list(pas) + "};  // passive coordinates");
        pr.line("S D[" + std::to_string(n * n) + "], b[" + N + "], dD[" + std::to_string(na * n * n) + "], db[" +
                std::to_string(na * n) + "], dbd[" + std::to_string(na * n) + "];");
        pr.assign(a);
        // D_uu (the passive rows and columns of D), factored straight-line; X = D_uu⁻¹ D_ua, y = D_uu⁻¹ b_u.
        pr.line("// D_uu = D[pas][pas]:");
        UnrolledLdlt ldlt(
            nu, [&](int i, int j) { return "D[" + std::to_string(pas[i] * n + pas[j]) + "]"; },
            [&](int i, int j) { return static_cast<bool>(zero_D[pas[i] * n + pas[j]]); });
        ldlt.factor(pr);
        std::vector<std::string> x;
        for (int r = 0; r < nu; ++r) x.push_back("x[" + std::to_string(r) + "]");
        auto [solve_lines, solve_ops] = ldlt.solve(x, x, x, "z");
        OpCount all_solves;
        for (int j = 0; j < na; ++j) all_solves += solve_ops;
        pr.line("S X[" + std::to_string(na * nu) + "];  // column j: D_uu⁻¹ D_u,act[j]");
        pr.line("for (int j = 0; j < " + NA + "; ++j) {", all_solves);
        pr.line("  S* x = X + j * " + NU + ";");
        pr.line("  for (int r = 0; r < " + NU + "; ++r) x[r] = D[pas[r] * " + N + " + act[j]];");
        for (const std::string& l : solve_lines) pr.line("  " + l);
        pr.line("}");
        pr.line("S y[" + NU + "];  // D_uu⁻¹ b_u");
        pr.line("{", solve_ops);
        pr.line("  S* x = y;");
        pr.line("  for (int r = 0; r < " + NU + "; ++r) x[r] = b[pas[r]];");
        for (const std::string& l : solve_lines) pr.line("  " + l);
        pr.line("}");
        std::string txt = R"(for (int i = 0; i < NA; ++i) {
  S bi = b[act[i]];
  for (int r = 0; r < NU; ++r) bi -= D[act[i] * N + pas[r]] * y[r];
  bbar[i] = bi;
  for (int j = 0; j < NA; ++j) {
    S dij = D[act[i] * N + act[j]];
    for (int r = 0; r < NU; ++r) dij -= D[act[i] * N + pas[r]] * X[j * NU + r];
    Dbar[i * NA + j] = dij;
  }
}
for (int k = 0; k < NA; ++k) {
  const S* dDk = dD + k * N * N;
  for (int i = 0; i < NA; ++i) {
    // ∂b̄_i/∂q_k = ∂b_a − ∂D_au y − Xᵀ∂b_u + Xᵀ∂D_uu y
    S g = db[k * N + act[i]];
    S gd = dbd[k * N + act[i]];
    for (int r = 0; r < NU; ++r) {
      g -= dDk[act[i] * N + pas[r]] * y[r] + X[i * NU + r] * db[k * N + pas[r]];
      gd -= X[i * NU + r] * dbd[k * N + pas[r]];
      for (int s = 0; s < NU; ++s) g += X[i * NU + r] * dDk[pas[r] * N + pas[s]] * y[s];
    }
    dbbar_dq[i * NA + k] = g;
    dbbar_dqd[i * NA + k] = gd;
    for (int j = 0; j < NA; ++j) {
      // ∂D̄_ij/∂q_k = ∂D_aa − ∂D_au X − Xᵀ∂D_ua + Xᵀ∂D_uu X
      S h = dDk[act[i] * N + act[j]];
      for (int r = 0; r < NU; ++r) {
        h -= dDk[act[i] * N + pas[r]] * X[j * NU + r] + X[i * NU + r] * dDk[pas[r] * N + act[j]];
        for (int s = 0; s < NU; ++s) h += X[i * NU + r] * dDk[pas[r] * N + pas[s]] * X[j * NU + s];
      }
      dDbar[(k * NA + i) * NA + j] = h;
    }
  }
})";
        auto replace_all = [](std::string str, const std::string& from, const std::string& to) {
          size_t pos = 0;
          while ((pos = str.find(from, pos)) != std::string::npos) {
            str.replace(pos, from.size(), to);
            pos += to.size();
          }
          return str;
        };
        txt = replace_all(replace_all(replace_all(txt, "NU", NU), "NA", NA), " N ", " " + N + " ");
        txt = replace_all(txt, " N;", " " + N + ";");
        txt = replace_all(txt, "* N]", "* " + N + "]");
        std::stringstream ss(txt);
        std::string line;
        long ops = static_cast<long>(na) * na * na * (4 * nu + 4 * nu * nu) + na * na * 2 * nu;  // dominant loops
        bool first = true;
        while (std::getline(ss, line)) {
          pr.line(line, first ? OpCount{ops / 2, ops / 2, 0, 0} : OpCount{});
          first = false;
        }
      });
}

void Emitter::emit_all() {
  const int n = km.n, m = km.m, nx = 2 * n;
  const std::string N = std::to_string(n);
  const std::string P = km.num_lock > 0 || opt.symbolic_parameters ? ", const S* p" : "";

  // ∂D/∂q_k for kernel coordinates.
  dD.assign(n, {});
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) dD[k].push_back(mass_poly(i, j).diff_angle(km.coord[k]));

  auto assign_matrix_lower = [&](FunctionBuilder&, const std::string& target, const std::function<Expr(int, int)>& f,
                                 bool mirror) {
    std::vector<std::pair<std::string, Expr>> a;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) a.push_back({target + "[" + std::to_string(i * n + j) + "]", f(i, j)});
    return [a, target, n, mirror](CsePrinter& pr) {
      pr.assign(a);
      if (!mirror) return;
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
          pr.line(target + "[" + std::to_string(i * n + j) + "] = " + target + "[" + std::to_string(j * n + i) + "];");
    };
  };

  function("D(q): mass matrix, num_q×num_q row-major, kg·m² (thesis eq. 9).",
           "void mass_matrix(const S* q" + P + ", S* D)", "mass_matrix", [&](FunctionBuilder& fb) {
             auto w = assign_matrix_lower(
                 fb, "D", [&](int i, int j) { return fb.to_expr(mass_poly(i, j)); }, true);
             w(fb.begin());
           });

  function("∂D/∂q_k: num_q matrices of num_q×num_q, dD[k*num_q*num_q + i*num_q + j] = ∂D_ij/∂q_k.",
           "void mass_matrix_partials(const S* q" + P + ", S* dD)", "mass_matrix_partials", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             for (int k = 0; k < n; ++k)
               for (int i = 0; i < n; ++i)
                 for (int j = 0; j <= i; ++j)
                   a.push_back({"dD[" + std::to_string(k * n * n + i * n + j) + "]", fb.to_expr(dD[k][i * n + j])});
             CsePrinter& pr = fb.begin();
             pr.assign(a);
             for (int k = 0; k < n; ++k)
               for (int i = 0; i < n; ++i)
                 for (int j = i + 1; j < n; ++j)
                   pr.line("dD[" + std::to_string(k * n * n + i * n + j) + "] = dD[" +
                           std::to_string(k * n * n + j * n + i) + "];");
           });

  function(
      "C(q, q̇): Coriolis and centripetal matrix from the Christoffel symbols, num_q×num_q row-major "
      "(so that Ḋ − 2C is skew-symmetric).",
      "void coriolis_matrix(const S* q, const S* qd" + P + ", S* C)", "coriolis_matrix", [&](FunctionBuilder& fb) {
        std::vector<std::pair<std::string, Expr>> a;
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            // Restrict the phase's Christoffel sum to the kernel's velocities.
            TrigPoly cij(*phase.space);
            for (int k = 0; k < n; ++k) {
              int pi = km.coord[i], pj = km.coord[j], pk = km.coord[k];
              const int pn = phase.n();
              TrigPoly chr = 0.5 * (phase.mass_matrix[pi * pn + pj].diff_angle(pk) +
                                    phase.mass_matrix[pi * pn + pk].diff_angle(pj) -
                                    phase.mass_matrix[pj * pn + pk].diff_angle(pi));
              cij += chr * TrigPoly::variable(*phase.space, phase.vars.qd(pk));
            }
            a.push_back({"C[" + std::to_string(i * n + j) + "]", fb.to_expr(cij)});
          }
        fb.begin().assign(a);
      });

  function("g(q) = ∂V/∂q: gravity torques, num_q, N·m (thesis eq. 11).", "void gravity(const S* q" + P + ", S* g)",
           "gravity", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             for (int i = 0; i < n; ++i)
               a.push_back({"g[" + std::to_string(i) + "]", fb.to_expr(phase.gravity[km.coord[i]])});
             fb.begin().assign(a);
           });

  // Bias, inverse and forward dynamics and the dynamics Jacobian are printed in the body frame.
  const BodyFrame bf(phase, km);
  auto idx = [](int i) { return std::to_string(i); };
  // out_k = body_k + Σ_{c child of k} out_c from the outermost bodies inward, i.e. out = Tᵀ body.
  auto subtree_sums = [&](CsePrinter& pr, const std::string& out, const std::string& body,
                          const std::vector<bool>& zero) {
    for (auto it = km.body_order.rbegin(); it != km.body_order.rend(); ++it) {
      const int k = *it;
      std::vector<std::string> t;
      if (!zero[k]) t.push_back(body + idx(k));
      for (int c : km.body_children[k]) t.push_back(out + "[" + idx(c) + "]");
      pr.line(out + "[" + idx(k) + "] = " + (t.empty() ? std::string("S(0)") : join(t, " + ")) + ";",
              OpCount{t.empty() ? 0 : static_cast<long>(t.size()) - 1, 0, 0, 0});
    }
  };
  auto named_vector = [&](FunctionBuilder& fb, const std::string& name, const std::function<Expr(int)>& f,
                          std::vector<std::pair<std::string, Expr>>& a, std::vector<bool>& zero) {
    zero.assign(n, false);
    for (int g = 0; g < n; ++g) {
      Expr e = f(g);
      zero[g] = e == fb.pool().zero();
      if (!zero[g]) a.push_back({"const S " + name + idx(g), e});
    }
  };

  function("b(q, q̇) = C(q, q̇) q̇ + g(q): bias torques, num_q, N·m (thesis eq. 25).",
           "void bias(const S* q, const S* qd" + P + ", S* b)", "bias", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             std::vector<bool> zero;
             named_vector(
                 fb, "b_body", [&](int g) { return fb.to_expr(bf.b[g]); }, a, zero);
             CsePrinter& pr = fb.begin();
             pr.line("// Body frame (w: absolute angular velocities): b_body = T⁻ᵀ b, then b = Tᵀ b_body.");
             pr.assign(a);
             subtree_sums(pr, "b", "b_body", zero);
           });

  function(
      "τ = D(q) q̈ + C(q, q̇) q̇ + g(q): generalized torques on every coordinate, num_q, N·m (eq. 8).",
      "void inverse_dynamics(const S* q, const S* qd, const S* qdd" + P + ", S* tau)", "inverse_dynamics",
      [&](FunctionBuilder& fb) {
        fb.define_alpha_from_qdd();
        std::vector<std::pair<std::string, Expr>> a;
        std::vector<bool> zero;
        named_vector(
            fb, "tau_body",
            [&](int g) {
              TrigPoly t = bf.b[g];
              for (int h = 0; h < n; ++h) t += bf.M[g * n + h] * bf.alpha(h);
              return fb.to_expr(t);
            },
            a, zero);
        CsePrinter& pr = fb.begin();
        pr.line(
            "// Body frame (w, a: absolute angular velocities and accelerations): tau_body = T⁻ᵀ tau = M a + b_body,");
        pr.line("// M = T⁻ᵀ D T⁻¹; then tau = Tᵀ tau_body.");
        pr.assign(a);
        subtree_sums(pr, "tau", "tau_body", zero);
      });

  // M (lower triangle) and f = T⁻ᵀ (B u − b) in the body frame, with its straight-line LDLᵀ.
  struct BodySystem {
    std::vector<std::pair<std::string, Expr>> assign;
    std::vector<bool> zero_M, zero_f;
    std::unique_ptr<UnrolledLdlt> ldlt;
    std::vector<std::string> f, a_target, a_ref;
  };
  auto body_system = [&](FunctionBuilder& fb) {
    auto s = std::make_unique<BodySystem>();
    s->zero_M.assign(n * n, false);
    const std::vector<bool>* zero_M = &s->zero_M;
    s->ldlt = std::make_unique<UnrolledLdlt>(
        n, [n](int i, int j) { return matrix_entry_name("M", i, j, n); },
        [zero_M, n](int i, int j) { return (*zero_M)[i * n + j]; });
    for (int g = 0; g < n; ++g)
      for (int h = 0; h <= g; ++h) {
        Expr e = fb.to_expr(bf.M[g * n + h]);
        s->zero_M[g * n + h] = e == fb.pool().zero();
        if (!s->zero_M[g * n + h]) s->assign.push_back({"const S " + matrix_entry_name("M", g, h, n), e});
      }
    named_vector(
        fb, "f",
        [&](int g) {
          std::vector<Expr> t{fb.to_expr(-1.0 * bf.b[g])};
          for (int k = 0; k < m; ++k) {
            Expr u = fb.symbol("u:" + idx(k), "u[" + idx(k) + "]");
            const int c = km.input_coord[k];
            if (c == g) t.push_back(u);
            if (km.body_parent[c] == g) t.push_back(fb.pool().neg(u));
          }
          return fb.pool().add(t);
        },
        s->assign, s->zero_f);
    for (int g = 0; g < n; ++g) {
      s->f.push_back(s->zero_f[g] ? "" : "f" + idx(g));
      s->a_target.push_back("const S a" + idx(g));
      s->a_ref.push_back("a" + idx(g));
    }
    return s;
  };
  // Prints M, f, the factor and φ̈ = a = M⁻¹ f.
  auto print_body_solve = [&](CsePrinter& pr, BodySystem& s) {
    pr.line("// Body frame (w: absolute angular velocities): M = T⁻ᵀ D T⁻¹ (lower triangle), f = T⁻ᵀ (B u − b),");
    pr.line("// M a = f for the absolute angular accelerations a, q̈ = T⁻¹ a.");
    pr.assign(s.assign);
    s.ldlt->factor(pr);
    auto [lines, ops] = s.ldlt->solve(s.f, s.a_target, s.a_ref, "y");
    for (size_t i = 0; i < lines.size(); ++i) pr.line(lines[i], i == 0 ? ops : OpCount{});
  };
  auto inner_minus = [&](const std::function<std::string(int)>& v, int i) {  // (T⁻¹ v)_i
    const int b = km.body_parent[i];
    return v(i) + (b >= 0 ? " - " + v(b) : std::string());
  };
  auto a_at = [&](int j) { return "a" + idx(j); };
  auto x_at = [&](int j) { return "x[" + idx(j) + "]"; };

  function(
      "q̈ = D(q)⁻¹ (B u − b(q, q̇)): forward dynamics, num_q, rad/s²; u has num_u motor torques (N·m) on "
      "input_coordinates. Solved in the body frame (absolute link angles): M = T⁻ᵀ D T⁻¹ ≻ 0 is factored as "
      "LDLᵀ.",
      "void forward_dynamics(const S* q, const S* qd, const S* u" + P + ", S* qdd)", "forward_dynamics",
      [&](FunctionBuilder& fb) {
        auto s = body_system(fb);
        CsePrinter& pr = fb.begin();
        print_body_solve(pr, *s);
        for (int i = 0; i < n; ++i)
          pr.line("qdd[" + idx(i) + "] = " + inner_minus(a_at, i) + ";",
                  OpCount{km.body_parent[i] >= 0 ? 1 : 0, 0, 0, 0});
      });

  function(
      "A = ∂f/∂x (num_x×num_x) and B = ∂f/∂u (num_x×num_u), row-major, of x' = f(x, u) = [q̇; q̈] at "
      "x = [q; q̇]. In the body frame (M a = f as in forward_dynamics, φ = T q, ω = T q̇): "
      "∂a/∂φ_h = −M⁻¹(∂M/∂φ_h a + ∂b_body/∂φ_h), ∂a/∂ω_h = −M⁻¹ ∂b_body/∂ω_h, ∂a/∂u = M⁻¹ T⁻ᵀ B; "
      "∂q̈/∂q = T⁻¹ (∂a/∂φ) T, ∂q̈/∂q̇ = T⁻¹ (∂a/∂ω) T, ∂q̈/∂u = T⁻¹ ∂a/∂u.",
      "void dynamics_jacobian(const S* q, const S* qd, const S* u" + P + ", S* A, S* B)", "dynamics_jacobian",
      [&](FunctionBuilder& fb) {
        auto s = body_system(fb);
        // Right-hand sides, column-major: −(∂M/∂φ_h a + ∂b_body/∂φ_h), then −∂b_body/∂ω_h.
        std::vector<std::pair<std::string, Expr>> cols;
        for (int h = 0; h < n; ++h)
          for (int g = 0; g < n; ++g) {
            TrigPoly t = bf.diff_angle(bf.b[g], h);
            for (int j = 0; j < n; ++j) t += bf.diff_angle(bf.M[g * n + j], h) * bf.alpha(j);
            cols.push_back({"J[" + idx(h * n + g) + "]", fb.to_expr(-1.0 * t)});
          }
        for (int h = 0; h < n; ++h)
          for (int g = 0; g < n; ++g)
            cols.push_back({"J[" + idx((n + h) * n + g) + "]", fb.to_expr(-1.0 * bf.b[g].diff_var(bf.omega_var(h)))});
        CsePrinter& pr = fb.begin();
        print_body_solve(pr, *s);
        const int nc = 2 * n + m;
        pr.line("S J[" + idx(nc * n) +
                "];  // columns: ∂a/∂φ_h, ∂a/∂ω_h, ∂a/∂u_k (right-hand sides, then solved in place)");
        pr.assign(cols);
        pr.line("for (int i = " + idx(2 * n * n) + "; i < " + idx(nc * n) + "; ++i) J[i] = S(0);  // T⁻ᵀ B");
        for (int k = 0; k < m; ++k) {
          const int c = km.input_coord[k], b = km.body_parent[c];
          pr.line("J[" + idx((2 * n + k) * n + c) + "] = S(1);");
          if (b >= 0) pr.line("J[" + idx((2 * n + k) * n + b) + "] = S(-1);");
        }
        std::vector<std::string> x;
        for (int i = 0; i < n; ++i) x.push_back("x[" + idx(i) + "]");
        auto [lines, ops] = s->ldlt->solve(x, x, x, "z");
        OpCount all;
        for (int r = 0; r < nc; ++r) all += ops;
        pr.line("for (int c = 0; c < " + idx(nc) + "; ++c) {  // M⁻¹ each column", all);
        pr.line("  S* x = J + " + idx(n) + " * c;");
        for (const std::string& l : lines) pr.line("  " + l);
        pr.line("}");
        pr.line(
            "// ∂/∂q_k = Σ_h T_hk ∂/∂φ_h and ∂/∂q̇_k = Σ_h T_hk ∂/∂ω_h: add each body's columns into its inner body's.");
        for (auto it = km.body_order.rbegin(); it != km.body_order.rend(); ++it)
          for (int c : km.body_children[*it])
            pr.line("for (int i = 0; i < " + idx(n) + "; ++i) J[" + idx(*it * n) + " + i] += J[" + idx(c * n) +
                        " + i], J[" + idx((n + *it) * n) + " + i] += J[" + idx((n + c) * n) + " + i];",
                    OpCount{2 * n, 0, 0, 0});
        pr.line("for (int i = 0; i < " + idx(nx * nx) + "; ++i) A[i] = S(0);");
        pr.line("for (int i = 0; i < " + idx(n) + "; ++i) A[i * " + idx(nx) + " + " + idx(n) + " + i] = S(1);");
        OpCount rows;
        for (int i = 0; i < n; ++i) rows.add += km.body_parent[i] >= 0 ? 1 : 0;
        OpCount rows_a, rows_b;
        for (int r = 0; r < nx; ++r) rows_a += rows;
        for (int r = 0; r < m; ++r) rows_b += rows;
        pr.line("for (int c = 0; c < " + idx(nx) + "; ++c) {  // ∂q̈/∂x = T⁻¹ ∂a/∂x", rows_a);
        pr.line("  const S* x = J + " + idx(n) + " * c;");
        for (int i = 0; i < n; ++i) pr.line("  A[" + idx((n + i) * nx) + " + c] = " + inner_minus(x_at, i) + ";");
        pr.line("}");
        pr.line("for (int i = 0; i < " + idx(n * m) + "; ++i) B[i] = S(0);  // ∂q̇/∂u = 0");
        pr.line("for (int c = 0; c < " + idx(m) + "; ++c) {  // ∂q̈/∂u = T⁻¹ ∂a/∂u", rows_b);
        pr.line("  const S* x = J + " + idx(n) + " * (" + idx(2 * n) + " + c);");
        for (int i = 0; i < n; ++i) pr.line("  B[" + idx((n + i) * m) + " + c] = " + inner_minus(x_at, i) + ";");
        pr.line("}");
      });

  if (spec.kind == VariantKind::free) emit_reduced(bf);

  function("T(q, q̇): kinetic energy, J.", "S kinetic_energy(const S* q, const S* qd" + P + ")", "kinetic_energy",
           [&](FunctionBuilder& fb) {
             Expr e = fb.to_expr(bf.rates(*phase.kinetic_energy));  // ½ ωᵀ M ω
             CsePrinter& pr = fb.begin();
             pr.assign({{"const S T", e}});
             pr.line("return T;");
           });
  function("V(q): potential energy, J (zero at the stance foot's height).", "S potential_energy(const S* q" + P + ")",
           "potential_energy", [&](FunctionBuilder& fb) {
             Expr e = fb.to_expr(*phase.potential_energy);
             CsePrinter& pr = fb.begin();
             pr.assign({{"const S V", e}});
             pr.line("return V;");
           });
  function("Positions of point_names (x forward, y up; m), num_points×2 row-major; the stance foot is the origin.",
           "void joint_positions(const S* q" + P + ", S* P)", "joint_positions", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             for (size_t i = 0; i < phase.point_names.size(); ++i) {
               a.push_back({"P[" + std::to_string(2 * i) + "]", fb.to_expr(phase.point_x[i])});
               a.push_back({"P[" + std::to_string(2 * i + 1) + "]", fb.to_expr(phase.point_y[i])});
             }
             fb.begin().assign(a);
           });
  function(
      "Upper and lower end of each link in link_names order (m): E[4*l..4*l+3] = x_top, y_top, x_bottom, y_bottom.",
      "void link_endpoints(const S* q" + P + ", S* E)", "link_endpoints", [&](FunctionBuilder& fb) {
        std::vector<std::pair<std::string, Expr>> a;
        for (size_t l = 0; l < table.links.size(); ++l) {
          a.push_back({"E[" + std::to_string(4 * l) + "]", fb.to_expr(phase.link_top_x[l])});
          a.push_back({"E[" + std::to_string(4 * l + 1) + "]", fb.to_expr(phase.link_top_y[l])});
          a.push_back({"E[" + std::to_string(4 * l + 2) + "]", fb.to_expr(phase.link_bottom_x[l])});
          a.push_back({"E[" + std::to_string(4 * l + 3) + "]", fb.to_expr(phase.link_bottom_y[l])});
        }
        fb.begin().assign(a);
      });
  function("Whole-body centre of mass (x, y), m.", "void center_of_mass(const S* q" + P + ", S* com)", "center_of_mass",
           [&](FunctionBuilder& fb) {
             Expr mx = fb.to_expr(*phase.mass_moment_x), my = fb.to_expr(*phase.mass_moment_y);
             Expr inv = fb.pool().pow(fb.to_expr(*phase.total_mass), -1);
             fb.begin().assign({{"com[0]", fb.pool().mul(mx, inv)}, {"com[1]", fb.pool().mul(my, inv)}});
           });
}

}  // namespace

EmittedVariant emit_variant(const LinkTable& table, const SupportPhase& phase, const VariantSpec& spec,
                            const EmitOptions& opt) {
  const int pn = phase.n();
  // Validate the passive set against this phase.
  std::set<std::string> seen;
  for (const std::string& j : spec.passive) {
    if (phase.coordinate_index(j) < 0) {
      bool is_joint = false;
      for (const Foot& f : table.feet) is_joint |= (f.ankle == j);
      for (const Link& L : table.links) is_joint |= (L.joint == j);
      throw std::invalid_argument(is_joint ? "joint '" + j + "' is not a joint of the " + phase.name +
                                                 " support phase (the swing foot's ankle is not a joint)"
                                           : "unknown joint '" + j + "'");
    }
    if (!seen.insert(j).second) throw std::invalid_argument("joint '" + j + "' is listed twice in the passive set");
  }
  if (spec.kind != VariantKind::full && spec.passive.empty())
    throw std::invalid_argument("variant " + spec.name + ": a free or locked variant needs a passive joint");
  if (static_cast<int>(spec.passive.size()) >= pn)
    throw std::invalid_argument("variant " + spec.name + ": the passive set holds every joint; nothing is actuated");

  Emitter em{table, phase, spec, opt, {}, {}, {}, {}, {}, {}, "", "", {}};
  KernelModel& km = em.km;
  km.phase = &phase;
  km.symbolic_parameters = opt.symbolic_parameters;
  km.kernel_of.assign(pn, -1);
  km.lock_of.assign(pn, -1);
  std::vector<bool> passive(pn, false);
  for (const std::string& j : spec.passive) passive[phase.coordinate_index(j)] = true;
  for (int i = 0; i < pn; ++i) {
    if (spec.kind == VariantKind::locked && passive[i]) {
      km.lock_of[i] = km.num_lock++;
      continue;
    }
    km.kernel_of[i] = km.n++;
    km.coord.push_back(i);
  }
  for (int k = 0; k < km.n; ++k)
    if (!(spec.kind == VariantKind::free && passive[km.coord[k]])) km.input_coord.push_back(k);
  km.m = static_cast<int>(km.input_coord.size());
  for (int i = 0; i < pn; ++i)
    km.angle_text.push_back(km.lock_of[i] >= 0 ? "p[" + std::to_string(km.lock_of[i]) + "]"
                                               : "q[" + std::to_string(km.kernel_of[i]) + "]");
  const PhaseVariables& V = phase.vars;
  km.subst_value.assign(phase.space->num_vars, 0.0);
  km.subst.assign(phase.space->num_vars, false);
  if (!opt.symbolic_parameters)
    for (int v = 0; v < V.num_params(); ++v) km.subst_value[v] = V.param_values[v], km.subst[v] = true;
  km.locked_rate.assign(phase.space->num_vars, false);
  for (int i = 0; i < pn; ++i)
    if (km.lock_of[i] >= 0)  // a locked joint does not move
      km.subst[V.qd(i)] = km.subst[V.qdd(i)] = km.locked_rate[V.qd(i)] = km.locked_rate[V.qdd(i)] = true;

  // Bodies: each link belongs to the body of the nearest unlocked joint on its way to the stance
  // foot (the ground when the stance ankle is locked and no unlocked joint lies between).
  {
    const int nl = static_cast<int>(phase.links.size());
    std::vector<int> body_of_link(nl, -1);
    for (int l = 0; l < nl; ++l) {  // breadth-first: inner links first
      const PhaseLink& pl = phase.links[l];
      body_of_link[l] = km.lock_of[pl.joint] < 0 ? km.kernel_of[pl.joint] : pl.inner < 0 ? -1 : body_of_link[pl.inner];
    }
    km.body_parent.assign(km.n, -1);
    km.body_children.assign(km.n, {});
    km.body_links.assign(km.n, "");
    for (int l = 0; l < nl; ++l) {
      const PhaseLink& pl = phase.links[l];
      const int b = body_of_link[l];
      if (b >= 0) km.body_links[b] += (km.body_links[b].empty() ? "" : ", ") + table.links[pl.link].name;
      if (km.lock_of[pl.joint] >= 0) continue;
      const int k = km.kernel_of[pl.joint];
      km.body_order.push_back(k);
      km.body_parent[k] = pl.inner < 0 ? -1 : body_of_link[pl.inner];
      if (km.body_parent[k] >= 0) km.body_children[km.body_parent[k]].push_back(k);
    }
  }

  EmittedVariant out;
  out.spec = spec;
  for (int k = 0; k < km.n; ++k) out.coordinates.push_back(phase.coordinates[km.coord[k]]);
  for (int k = 0; k < km.m; ++k) out.inputs.push_back(out.coordinates[km.input_coord[k]]);
  out.passive = spec.passive;
  out.points = phase.point_names;
  for (const Link& L : table.links) out.links.push_back(L.name);
  for (int i = 0; i < pn; ++i)
    if (km.lock_of[i] >= 0) out.params.push_back("lock:" + phase.coordinates[i]);
  if (opt.symbolic_parameters)
    for (const std::string& p : V.param_names) out.params.push_back(p);
  out.num_q = km.n;
  out.num_u = km.m;
  out.has_reduced = spec.kind == VariantKind::free;

  em.emit_all();

  const std::string ns = "bipedlqr::generated::" + model_namespace(table, opt) + "::" + spec.name;
  std::string kind = spec.kind == VariantKind::full ? "full" : spec.kind == VariantKind::free ? "free" : "locked";
  std::ostringstream banner;
  banner << "// Generated by bipedgen " << kGeneratorVersion << " from the link table " << opt.link_table_label
         << "\n// (model '" << table.name << "', FNV-1a 64 " << table.content_hash << "). Do not edit.\n"
         << "//\n// Variant " << spec.name << ": support phase " << phase.name << " (the "
         << table.feet[phase.stance_foot].name << " foot pinned at the origin), " << kind;
  if (!spec.passive.empty()) banner << " passive joints: " << join(spec.passive, ", ");
  banner << ".\n// Coordinates q (rad), relative joint angles measured outward from the stance foot:\n";
  for (int k = 0; k < km.n; ++k) banner << "//   q[" << k << "] = " << out.coordinates[k] << "\n";
  if (km.num_lock) {
    banner << "// Run-time parameters p (rad): the locked joints' angles\n";
    for (int i = 0; i < pn; ++i)
      if (km.lock_of[i] >= 0) banner << "//   p[" << km.lock_of[i] << "] = " << phase.coordinates[i] << "\n";
  }
  if (opt.symbolic_parameters)
    banner << "// Link parameters p[" << km.num_lock << "…" << km.num_lock + V.num_params() - 1
           << "] in param_names order (SI units).\n";
  banner << "// Inputs u (N·m): motor torques of input_names. Matrices are row-major.\n"
         << "// Trigonometric temporaries: cI / sI = cos / sin(q[I] + …), e.g. c0p1m3 = cos(q0 + q1 − q3),\n"
         << "// indices over the phase's coordinates (" << join(phase.coordinates, ", ") << ").\n"
         << "// Operation counts (add+mul+div+call) per function:\n";
  for (const auto& f : em.functions)
    banner << "//   " << f.name << ": " << f.ops.total() << " (" << f.ops.add << " add, " << f.ops.mul << " mul, "
           << f.ops.div << " div, " << f.ops.call << " call)\n";

  std::ostringstream h;
  h << banner.str() << "#pragma once\n\nnamespace " << ns << " {\n\n";
  h << "inline constexpr int num_q = " << km.n << ";       ///< coordinates\n";
  h << "inline constexpr int num_u = " << km.m << ";       ///< motor inputs\n";
  h << "inline constexpr int num_x = " << 2 * km.n << ";      ///< state [q; q̇]\n";
  h << "inline constexpr int num_p = " << out.params.size() << ";       ///< run-time parameters\n";
  h << "inline constexpr int num_points = " << out.points.size() << ";\n";
  h << "inline constexpr int num_links = " << out.links.size() << ";\n";
  h << "inline constexpr const char* coordinate_names[] = {" << quoted_list(out.coordinates) << "};\n";
  h << "inline constexpr const char* input_names[] = {" << quoted_list(out.inputs) << "};\n";
  h << "inline constexpr int input_coordinates[] = {";
  for (int k = 0; k < km.m; ++k) h << (k ? ", " : "") << km.input_coord[k];
  h << "};  ///< the coordinate each input drives\n";
  if (spec.kind == VariantKind::free) {
    h << "inline constexpr int passive_coordinates[] = {";
    bool first = true;
    for (int k = 0; k < km.n; ++k)
      if (std::find(km.input_coord.begin(), km.input_coord.end(), k) == km.input_coord.end())
        h << (first ? "" : ", ") << k, first = false;
    h << "};  ///< the free joints\n";
  }
  h << "inline constexpr const char* param_names[] = {" << quoted_list(out.params) << "};\n";
  h << "inline constexpr const char* point_names[] = {" << quoted_list(out.points) << "};\n";
  h << "inline constexpr const char* link_names[] = {" << quoted_list(out.links) << "};\n\n";
  h << em.h.str();
  h << "}  // namespace " << ns << "\n";

  std::ostringstream c;
  c << banner.str() << "#include \"" << spec.name << ".h\"\n\n#include <cmath>\n\n#include \"sin_cos.h\"\n\nnamespace "
    << ns << " {\n\n";
  c << em.c.str();
  c << "// Instantiations for double and float.\n";
  for (const char* scalar : {"double", "float"}) {
    for (std::string sig : em.instantiations) {
      std::string s = "template " + sig;
      // Replace the scalar template parameter S by the concrete type.
      std::string r;
      for (size_t i = 0; i < s.size(); ++i) {
        bool word_s = s[i] == 'S' &&
                      (i == 0 || !(std::isalnum(static_cast<unsigned char>(s[i - 1])) || s[i - 1] == '_')) &&
                      (i + 1 == s.size() || !(std::isalnum(static_cast<unsigned char>(s[i + 1])) || s[i + 1] == '_'));
        if (word_s)
          r += scalar;
        else
          r += s[i];
      }
      auto paren = r.find('(');
      auto space = r.rfind(' ', paren);
      r.insert(paren, "<" + std::string(scalar) + ">");
      (void)space;
      c << r << ";\n";
    }
  }
  c << "\n}  // namespace " << ns << "\n";
  out.header = h.str();
  out.source = c.str();
  out.functions = em.functions;
  return out;
}

EmittedRegistry emit_registry(const LinkTable& table, const std::vector<EmittedVariant>& variants,
                              const EmitOptions& opt) {
  EmittedRegistry r;
  r.types_header = R"(// Generated by bipedgen. Do not edit. The model-independent type of a generated variant registry:
// every variant of every model seen through one interface (double precision kernels). Every model's
// copy of this file is identical; the include guard lets several models' registries meet in one TU.
#ifndef BIPEDLQR_GENERATED_VARIANT_REGISTRY_H
#define BIPEDLQR_GENERATED_VARIANT_REGISTRY_H

namespace bipedlqr::generated {

enum class VariantKind { full, free, locked };

/// One emitted variant. Kernels take the run-time parameters p (num_p values: the locked joints'
/// angles, then the link parameters when generated with --symbolic-parameters); p may be null when
/// num_p == 0. Array sizes and layouts are those of the variant's header.
struct Variant {
  const char* name;
  const char* phase;
  VariantKind kind;
  int num_q, num_u, num_p, num_passive, num_points, num_links;
  const char* const* coordinate_names;  ///< num_q
  const char* const* input_names;       ///< num_u
  const int* input_coordinates;         ///< num_u: the coordinate each input drives
  const char* const* passive_names;     ///< num_passive
  const char* const* param_names;       ///< num_p
  const char* const* point_names;       ///< num_points
  const char* const* link_names;        ///< num_links
  const char* operation_counts;         ///< "function=ops ..." as counted by bipedgen
  void (*mass_matrix)(const double* q, const double* p, double* D);
  void (*mass_matrix_partials)(const double* q, const double* p, double* dD);
  void (*coriolis_matrix)(const double* q, const double* qd, const double* p, double* C);
  void (*gravity)(const double* q, const double* p, double* g);
  void (*bias)(const double* q, const double* qd, const double* p, double* b);
  void (*inverse_dynamics)(const double* q, const double* qd, const double* qdd, const double* p, double* tau);
  void (*forward_dynamics)(const double* q, const double* qd, const double* u, const double* p, double* qdd);
  void (*dynamics_jacobian)(const double* q, const double* qd, const double* u, const double* p, double* A, double* B);
  double (*kinetic_energy)(const double* q, const double* qd, const double* p);
  double (*potential_energy)(const double* q, const double* p);
  void (*joint_positions)(const double* q, const double* p, double* P);
  void (*link_endpoints)(const double* q, const double* p, double* E);
  void (*center_of_mass)(const double* q, const double* p, double* com);
  /// Free variants only (else null): the reduced under-actuated model in the actuated coordinates,
  /// see the variant header's reduced_model.
  void (*reduced_model)(const double* q, const double* qd, const double* p, double* Dbar, double* bbar,
                        double* dDbar, double* dbbar_dq, double* dbbar_dqd);
};

/// A model's registry: its variants in a fixed order.
struct Model {
  const char* name;
  const char* link_table;
  const char* content_hash;  ///< FNV-1a 64 of the link table's bytes
  const Variant* variants;
  int num_variants;
  /// Every joint of the table (the links' joints in table order, then the feet's ankles) and its
  /// actuator torque limit in N·m from the link table, 0 where the table gives none.
  int num_joints;
  const char* const* joint_names;
  const double* torque_limits;
};

}  // namespace bipedlqr::generated

#endif  // BIPEDLQR_GENERATED_VARIANT_REGISTRY_H
)";
  const std::string id = model_namespace(table, opt);
  r.header = "// Generated by bipedgen " + std::string(kGeneratorVersion) + " from the link table " +
             opt.link_table_label + "\n// (model '" + table.name + "', FNV-1a 64 " + table.content_hash +
             "). Do not edit.\n#pragma once\n\n" +
             "#include \"variant_registry.h\"\n\nnamespace bipedlqr::generated::" + id +
             " {\n\n/// Every variant emitted for this model.\nconst Model& model();\n\n}  // namespace "
             "bipedlqr::generated::" +
             id + "\n";
  std::ostringstream c;
  c << "// Generated by bipedgen " << kGeneratorVersion << " from the link table " << opt.link_table_label
    << "\n// (model '" << table.name << "', FNV-1a 64 " << table.content_hash << "). Do not edit.\n";
  c << "#include \"registry.h\"\n\n";
  for (const auto& v : variants) c << "#include \"" << v.spec.name << ".h\"\n";
  c << "\nnamespace bipedlqr::generated::" << id << " {\n\nnamespace {\n\n";
  for (const auto& v : variants) {
    const std::string& n = v.spec.name;
    c << "const char* const " << n << "_passive[] = {" << quoted_list(v.passive) << "};\n";
  }
  // The joints and their actuator limits (0: none given), %.17g so that the value round-trips.
  std::vector<std::string> joints;
  std::string limits;
  auto add_joint = [&](const std::string& name, const std::optional<double>& limit) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", limit.value_or(0.0));
    joints.push_back(name);
    limits += (limits.empty() ? "" : ", ") + std::string(b);
  };
  for (const Link& L : table.links)
    if (!L.joint.empty()) add_joint(L.joint, L.torque_limit);
  for (const Foot& f : table.feet) add_joint(f.ankle, f.ankle_torque_limit);
  c << "\nconst char* const kJointNames[] = {" << quoted_list(joints) << "};\n";
  c << "const double kTorqueLimits[] = {" << limits << "};  // N·m, 0: none given\n";
  c << "\nconst Variant kVariants[] = {\n";
  for (const auto& v : variants) {
    const std::string& n = v.spec.name;
    const bool hp = !v.params.empty();
    auto P = [&](const char* name) { return hp ? std::string("const double* ") + name : std::string("const double*"); };
    std::string pa = hp ? ", p" : "";
    const char* kind = v.spec.kind == VariantKind::full ? "full" : v.spec.kind == VariantKind::free ? "free" : "locked";
    std::string phase = n.substr(0, n.find("_ssp") + 4);
    c << "    {\"" << n << "\", \"" << phase << "\", VariantKind::" << kind << ", " << v.num_q << ", " << v.num_u
      << ", " << v.params.size() << ", " << v.passive.size() << ", " << v.points.size() << ", " << v.links.size()
      << ",\n";
    c << "     " << n << "::coordinate_names, " << n << "::input_names, " << n << "::input_coordinates, " << n
      << "_passive, " << n << "::param_names, " << n << "::point_names, " << n << "::link_names,\n";
    std::string ops;
    for (const auto& f : v.functions) ops += (ops.empty() ? "" : " ") + f.name + "=" + std::to_string(f.ops.total());
    c << "     \"" << ops << "\",\n";
    c << "     [](const double* q, " << P("p") << ", double* D) { " << n << "::mass_matrix(q" << pa << ", D); },\n";
    c << "     [](const double* q, " << P("p") << ", double* dD) { " << n << "::mass_matrix_partials(q" << pa
      << ", dD); },\n";
    c << "     [](const double* q, const double* qd, " << P("p") << ", double* C) { " << n << "::coriolis_matrix(q, qd"
      << pa << ", C); },\n";
    c << "     [](const double* q, " << P("p") << ", double* g) { " << n << "::gravity(q" << pa << ", g); },\n";
    c << "     [](const double* q, const double* qd, " << P("p") << ", double* b) { " << n << "::bias(q, qd" << pa
      << ", b); },\n";
    c << "     [](const double* q, const double* qd, const double* qdd, " << P("p") << ", double* tau) { " << n
      << "::inverse_dynamics(q, qd, qdd" << pa << ", tau); },\n";
    c << "     [](const double* q, const double* qd, const double* u, " << P("p") << ", double* qdd) { " << n
      << "::forward_dynamics(q, qd, u" << pa << ", qdd); },\n";
    c << "     [](const double* q, const double* qd, const double* u, " << P("p") << ", double* A, double* B) { " << n
      << "::dynamics_jacobian(q, qd, u" << pa << ", A, B); },\n";
    c << "     [](const double* q, const double* qd, " << P("p") << ") { return " << n << "::kinetic_energy(q, qd" << pa
      << "); },\n";
    c << "     [](const double* q, " << P("p") << ") { return " << n << "::potential_energy(q" << pa << "); },\n";
    c << "     [](const double* q, " << P("p") << ", double* P) { " << n << "::joint_positions(q" << pa << ", P); },\n";
    c << "     [](const double* q, " << P("p") << ", double* E) { " << n << "::link_endpoints(q" << pa << ", E); },\n";
    c << "     [](const double* q, " << P("p") << ", double* com) { " << n << "::center_of_mass(q" << pa
      << ", com); },\n";
    if (v.has_reduced)
      c << "     [](const double* q, const double* qd, " << P("p") << ", double* Dbar, double* bbar, double* dDbar, "
        << "double* dbbar_dq, double* dbbar_dqd) { " << n << "::reduced_model(q, qd" << pa
        << ", Dbar, bbar, dDbar, dbbar_dq, dbbar_dqd); }},\n";
    else
      c << "     nullptr},\n";
  }
  c << "};\n\n}  // namespace\n\nconst Model& model() {\n  static const Model m{\"" << table.name << "\", \""
    << opt.link_table_label << "\", \"" << table.content_hash << "\", kVariants, " << variants.size()
    << ",\n                       " << joints.size()
    << ", kJointNames, kTorqueLimits};\n  return m;\n}\n\n}  // namespace bipedlqr::generated::" << id << "\n";
  r.source = c.str();
  return r;
}

}  // namespace bipedlqr::gen
