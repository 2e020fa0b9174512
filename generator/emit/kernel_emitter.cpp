#include "generator/emit/kernel_emitter.h"

#include <algorithm>
#include <functional>
#include <map>
#include <memory>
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

// The restriction of a support phase to the kernel's coordinates: locked joints become run-time
// angles with zero velocity; free joints stay coordinates without a motor.
struct KernelModel {
  const SupportPhase* phase = nullptr;
  int n = 0, m = 0;                  // kernel coordinates, inputs
  std::vector<int> coord;            // kernel coordinate → phase coordinate
  std::vector<int> kernel_of;        // phase coordinate → kernel coordinate or −1
  std::vector<int> lock_of;          // phase coordinate → lock-angle index or −1
  std::vector<int> input_coord;      // input k → kernel coordinate it drives
  std::vector<std::string> angle_text;  // phase coordinate → C++ spelling
  std::vector<double> subst_value;   // substitution for polynomial variables
  std::vector<bool> subst;
  bool symbolic_parameters = false;
  int num_lock = 0;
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
  Expr qd(int phase_i) { return symbol("qd:" + std::to_string(phase_i), "qd[" + std::to_string(km_.kernel_of[phase_i]) + "]"); }
  Expr qdd(int phase_i) { return symbol("qdd:" + std::to_string(phase_i), "qdd[" + std::to_string(km_.kernel_of[phase_i]) + "]"); }

  /// The TrigPoly as an expression, grouped by trig factor or by monomial, whichever has fewer groups.
  Expr to_expr(const TrigPoly& p0) {
    TrigPoly p = p0.substitute(km_.subst_value, km_.subst);
    const PhaseVariables& V = km_.phase->vars;
    auto var_expr = [&](int v) -> Expr {
      if (v < V.num_params()) return symbol("p:" + std::to_string(v), "p[" + std::to_string(km_.num_lock + v) + "]");
      if (v < V.num_params() + V.n) return qd(v - V.num_params());
      return qdd(v - V.num_params() - V.n);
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
      Expr t = k.trig == Trig::One ? pool_.one() : trig_.value(k.trig, k.combo);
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
    return *printer_;
  }
  CsePrinter& printer() { return *printer_; }

 private:
  const KernelModel& km_;
  sym::Pool pool_;
  TrigTable trig_;
  std::map<int, std::string> text_;
  std::unique_ptr<CsePrinter> printer_;
};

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
  std::string qsig, psig;                  // "const S* q" and ", const S* p" (or "")

  const TrigPoly& Dp(int i, int j) const { return phase.mass_matrix[km.coord[i] * phase.n() + km.coord[j]]; }
  const TrigPoly& bp(int i) const { return phase.bias[km.coord[i]]; }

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
    h << "/// " << doc << "\n";
    h << "template <typename S>\n" << signature << ";\n\n";
    c << "template <typename S>\n" << signature << " {\n";
    c << "  using std::cos;\n  using std::sin;\n";
    c << guards << text << "}\n\n";
    functions.push_back({name, fb.printer().ops()});
    instantiations.push_back(signature);
  }
  std::vector<std::string> instantiations;

  void emit_all();
  void emit_reduced();
};

// The reduced under-actuated model of a free variant (thesis eq. 23–25): with a = actuated and
// u = passive coordinates, X = D_uu⁻¹ D_ua and y = D_uu⁻¹ b_u (a flat LDLᵀ of D_uu, never a symbolic
// inverse), D̄ = D_aa − D_au X and b̄ = b_a − D_au y, so that τ_a = D̄ q̈_a + b̄ when τ_u = 0. Their
// Jacobians with respect to q_a and q̇_a follow by the product rule from the symbolic ∂D/∂q, ∂b/∂q
// and ∂b/∂q̇: ∂D̄ = ∂D_aa − ∂D_au X − Xᵀ∂D_ua + Xᵀ∂D_uu X, ∂b̄ = ∂b_a − ∂D_au y − Xᵀ∂b_u + Xᵀ∂D_uu y,
// ∂b̄/∂q̇ = ∂b_a/∂q̇ − Xᵀ ∂b_u/∂q̇.
void Emitter::emit_reduced() {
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
  function("Reduced under-actuated model (thesis eq. 23–25) in the actuated coordinates input_coordinates, the "
           "passive ones (passive_coordinates) taken from q, q̇: Dbar (num_u×num_u), bbar (num_u), "
           "dDbar[k*num_u*num_u + i*num_u + j] = ∂Dbar_ij/∂q_a[k], dbbar_dq[i*num_u + k] = ∂bbar_i/∂q_a[k], "
           "dbbar_dqd[i*num_u + k] = ∂bbar_i/∂q̇_a[k]; τ_a = Dbar q̈_a + bbar when the passive torques are zero.",
           "void reduced_model(const S* q, const S* qd" + P + ", S* Dbar, S* bbar, S* dDbar, S* dbbar_dq, S* dbbar_dqd)",
           "reduced_model", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             for (int i = 0; i < n; ++i)
               for (int j = 0; j < n; ++j) a.push_back({"D[" + std::to_string(i * n + j) + "]", fb.to_expr(Dp(i, j))});
             for (int i = 0; i < n; ++i) a.push_back({"b[" + std::to_string(i) + "]", fb.to_expr(bp(i))});
             for (int k = 0; k < na; ++k)
               for (int i = 0; i < n; ++i)
                 for (int j = 0; j < n; ++j)
                   a.push_back({"dD[" + std::to_string((k * n + i) * n + j) + "]", fb.to_expr(dD[act[k]][i * n + j])});
             for (int k = 0; k < na; ++k)
               for (int i = 0; i < n; ++i) {
                 a.push_back({"db[" + std::to_string(k * n + i) + "]", fb.to_expr(bp(i).diff_angle(km.coord[act[k]]))});
                 a.push_back({"dbd[" + std::to_string(k * n + i) + "]",
                              fb.to_expr(bp(i).diff_var(phase.vars.qd(km.coord[act[k]])))});
               }
             CsePrinter& pr = fb.begin();
             pr.line("constexpr int act[" + NA + "] = {" + list(act) + "};  // actuated coordinates");
             pr.line("constexpr int pas[" + NU + "] = {" + list(pas) + "};  // passive coordinates");
             pr.line("S D[" + std::to_string(n * n) + "], b[" + N + "], dD[" + std::to_string(na * n * n) + "], db[" +
                     std::to_string(na * n) + "], dbd[" + std::to_string(na * n) + "];");
             pr.assign(a);
             std::string txt = R"(S Duu[NU * NU];
for (int r = 0; r < NU; ++r)
  for (int c = 0; c < NU; ++c) Duu[r * NU + c] = D[pas[r] * N + pas[c]];
ldlt_factor<NU>(Duu);
S X[NA * NU];  // column j: D_uu⁻¹ D_u,act[j]
S y[NU];       // D_uu⁻¹ b_u
for (int j = 0; j < NA; ++j) {
  for (int r = 0; r < NU; ++r) X[j * NU + r] = D[pas[r] * N + act[j]];
  ldlt_solve<NU>(Duu, X + j * NU);
}
for (int r = 0; r < NU; ++r) y[r] = b[pas[r]];
ldlt_solve<NU>(Duu, y);
for (int i = 0; i < NA; ++i) {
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
               pr.line(line, first ? OpCount{ops / 2, ops / 2, nu, 0} : OpCount{});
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
      for (int j = 0; j < n; ++j) dD[k].push_back(Dp(i, j).diff_angle(km.coord[k]));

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
             auto w = assign_matrix_lower(fb, "D", [&](int i, int j) { return fb.to_expr(Dp(i, j)); }, true);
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
                   pr.line("dD[" + std::to_string(k * n * n + i * n + j) + "] = dD[" + std::to_string(k * n * n + j * n + i) + "];");
           });

  function("C(q, q̇): Coriolis and centripetal matrix from the Christoffel symbols, num_q×num_q row-major "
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
             for (int i = 0; i < n; ++i) a.push_back({"g[" + std::to_string(i) + "]", fb.to_expr(phase.gravity[km.coord[i]])});
             fb.begin().assign(a);
           });

  function("b(q, q̇) = C(q, q̇) q̇ + g(q): bias torques, num_q, N·m (thesis eq. 25).",
           "void bias(const S* q, const S* qd" + P + ", S* b)", "bias", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             for (int i = 0; i < n; ++i) a.push_back({"b[" + std::to_string(i) + "]", fb.to_expr(bp(i))});
             fb.begin().assign(a);
           });

  function("τ = D(q) q̈ + C(q, q̇) q̇ + g(q): generalized torques on every coordinate, num_q, N·m (eq. 8).",
           "void inverse_dynamics(const S* q, const S* qd, const S* qdd" + P + ", S* tau)", "inverse_dynamics",
           [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             for (int i = 0; i < n; ++i) {
               TrigPoly t = bp(i);
               for (int j = 0; j < n; ++j)
                 t += Dp(i, j) * TrigPoly::variable(*phase.space, phase.vars.qdd(km.coord[j]));
               a.push_back({"tau[" + std::to_string(i) + "]", fb.to_expr(t)});
             }
             fb.begin().assign(a);
           });

  // Right-hand side τ(u) − b on kernel coordinate i.
  auto rhs = [&](FunctionBuilder& fb, int i) {
    Expr e = fb.pool().neg(fb.to_expr(bp(i)));
    for (int k = 0; k < m; ++k)
      if (km.input_coord[k] == i) e = fb.pool().add(fb.symbol("u:" + std::to_string(k), "u[" + std::to_string(k) + "]"), e);
    return e;
  };
  auto mass_and_rhs = [&](FunctionBuilder& fb) {
    std::vector<std::pair<std::string, Expr>> a;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) a.push_back({"D[" + std::to_string(i * n + j) + "]", fb.to_expr(Dp(i, j))});
    for (int i = 0; i < n; ++i) a.push_back({"qdd[" + std::to_string(i) + "]", rhs(fb, i)});
    return a;
  };

  function("q̈ = D(q)⁻¹ (B u − b(q, q̇)): forward dynamics, num_q, rad/s²; u has num_u motor torques (N·m) on "
           "input_coordinates. D is factored as LDLᵀ in place (D ≻ 0 for any q).",
           "void forward_dynamics(const S* q, const S* qd, const S* u" + P + ", S* qdd)", "forward_dynamics",
           [&](FunctionBuilder& fb) {
             auto a = mass_and_rhs(fb);
             CsePrinter& pr = fb.begin();
             pr.line("S D[" + std::to_string(n * n) + "];");
             pr.assign(a);
             pr.line("ldlt_factor<" + N + ">(D);", OpCount{n * (n - 1) * (n + 1) / 6 * 2, n * (n - 1) * (n + 1) / 2, n, 0});
             pr.line("ldlt_solve<" + N + ">(D, qdd);", OpCount{n * (n - 1), n * n, 0, 0});
           });

  function("A = ∂f/∂x (num_x×num_x) and B = ∂f/∂u (num_x×num_u), row-major, of x' = f(x, u) = [q̇; q̈] at "
           "x = [q; q̇]: ∂q̈/∂q_k = −D⁻¹(∂D/∂q_k q̈ + ∂b/∂q_k), ∂q̈/∂q̇ = −D⁻¹ ∂b/∂q̇, ∂q̈/∂u = D⁻¹ B_u.",
           "void dynamics_jacobian(const S* q, const S* qd, const S* u" + P + ", S* A, S* B)", "dynamics_jacobian",
           [&](FunctionBuilder& fb) {
             auto a = mass_and_rhs(fb);
             // Columns: −(∂D/∂q_k q̈ + ∂b/∂q_k) for k < n, then −∂b/∂q̇_k.
             std::vector<std::pair<std::string, Expr>> cols;
             for (int k = 0; k < n; ++k)
               for (int i = 0; i < n; ++i) {
                 TrigPoly t = bp(i).diff_angle(km.coord[k]);
                 for (int j = 0; j < n; ++j)
                   t += dD[k][i * n + j] * TrigPoly::variable(*phase.space, phase.vars.qdd(km.coord[j]));
                 cols.push_back({"J[" + std::to_string(k * n + i) + "]", fb.pool().neg(fb.to_expr(t))});
               }
             for (int k = 0; k < n; ++k)
               for (int i = 0; i < n; ++i)
                 cols.push_back({"J[" + std::to_string((n + k) * n + i) + "]",
                                 fb.pool().neg(fb.to_expr(bp(i).diff_var(phase.vars.qd(km.coord[k]))))});
             CsePrinter& pr = fb.begin();
             pr.line("S D[" + std::to_string(n * n) + "];");
             pr.line("S qdd[" + N + "];");
             pr.assign(a);
             pr.line("ldlt_factor<" + N + ">(D);", OpCount{n * (n - 1) * (n + 1) / 6 * 2, n * (n - 1) * (n + 1) / 2, n, 0});
             pr.line("ldlt_solve<" + N + ">(D, qdd);", OpCount{n * (n - 1), n * n, 0, 0});
             pr.line("S J[" + std::to_string((2 * n + m) * n) + "];  // columns of ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂u");
             pr.assign(cols);
             pr.line("for (int k = 0; k < " + std::to_string(m * n) + "; ++k) J[" + std::to_string(2 * n * n) + " + k] = S(0);");
             for (int k = 0; k < m; ++k)
               pr.line("J[" + std::to_string((2 * n + k) * n + km.input_coord[k]) + "] = S(1);");
             pr.line("for (int c = 0; c < " + std::to_string(2 * n + m) + "; ++c) ldlt_solve<" + N + ">(D, J + " + N + " * c);",
                     OpCount{(2 * n + m) * n * (n - 1), (2 * n + m) * n * n, 0, 0});
             pr.line("for (int i = 0; i < " + std::to_string(nx * nx) + "; ++i) A[i] = S(0);");
             pr.line("for (int i = 0; i < " + N + "; ++i) A[i * " + std::to_string(nx) + " + " + N + " + i] = S(1);");
             pr.line("for (int c = 0; c < " + std::to_string(nx) + "; ++c)");
             pr.line("  for (int i = 0; i < " + N + "; ++i) A[(" + N + " + i) * " + std::to_string(nx) + " + c] = J[c * " + N + " + i];");
             pr.line("for (int i = 0; i < " + std::to_string(n * m) + "; ++i) B[i] = S(0);  // ∂q̇/∂u = 0");
             pr.line("for (int c = 0; c < " + std::to_string(m) + "; ++c)");
             pr.line("  for (int i = 0; i < " + N + "; ++i) B[(" + N + " + i) * " + std::to_string(m) + " + c] = J[(" +
                     std::to_string(2 * n) + " + c) * " + N + " + i];");
           });

  if (spec.kind == VariantKind::Free) emit_reduced();

  function("T(q, q̇): kinetic energy, J.", "S kinetic_energy(const S* q, const S* qd" + P + ")", "kinetic_energy",
           [&](FunctionBuilder& fb) {
             Expr e = fb.to_expr(*phase.kinetic_energy);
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
  function("Upper and lower end of each link in link_names order (m): E[4*l..4*l+3] = x_top, y_top, x_bottom, y_bottom.",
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
  if (spec.kind != VariantKind::Full && spec.passive.empty())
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
    if (spec.kind == VariantKind::Locked && passive[i]) {
      km.lock_of[i] = km.num_lock++;
      continue;
    }
    km.kernel_of[i] = km.n++;
    km.coord.push_back(i);
  }
  for (int k = 0; k < km.n; ++k)
    if (!(spec.kind == VariantKind::Free && passive[km.coord[k]])) km.input_coord.push_back(k);
  km.m = static_cast<int>(km.input_coord.size());
  for (int i = 0; i < pn; ++i)
    km.angle_text.push_back(km.lock_of[i] >= 0 ? "p[" + std::to_string(km.lock_of[i]) + "]"
                                               : "q[" + std::to_string(km.kernel_of[i]) + "]");
  const PhaseVariables& V = phase.vars;
  km.subst_value.assign(phase.space->num_vars, 0.0);
  km.subst.assign(phase.space->num_vars, false);
  if (!opt.symbolic_parameters)
    for (int v = 0; v < V.num_params(); ++v) km.subst_value[v] = V.param_values[v], km.subst[v] = true;
  for (int i = 0; i < pn; ++i)
    if (km.lock_of[i] >= 0) km.subst[V.qd(i)] = km.subst[V.qdd(i)] = true;  // a locked joint does not move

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
  out.has_reduced = spec.kind == VariantKind::Free;

  em.emit_all();

  const std::string ns = "bipedlqr::generated::" + cpp_identifier(table.name) + "::" + spec.name;
  std::string kind = spec.kind == VariantKind::Full ? "full" : spec.kind == VariantKind::Free ? "free" : "locked";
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
  for (const auto& f : em.functions) banner << "//   " << f.name << ": " << f.ops.total() << " (" << f.ops.add << " add, "
                                            << f.ops.mul << " mul, " << f.ops.div << " div, " << f.ops.call << " call)\n";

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
  if (spec.kind == VariantKind::Free) {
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
  c << banner.str() << "#include \"" << spec.name << ".h\"\n\n#include <cmath>\n\nnamespace " << ns << " {\n\n";
  c << "namespace {\n\n"
    << "// In-place LDLᵀ of a symmetric positive-definite N×N row-major matrix (lower triangle read):\n"
    << "// L below the diagonal, 1/d on the diagonal.\n"
    << "template <int N, typename S>\ninline void ldlt_factor(S* A) {\n"
    << "  S d[N];\n"
    << "  for (int j = 0; j < N; ++j) {\n"
    << "    S dj = A[j * N + j];\n"
    << "    for (int k = 0; k < j; ++k) dj -= A[j * N + k] * A[j * N + k] * d[k];\n"
    << "    d[j] = dj;\n"
    << "    const S inv_d = S(1) / dj;\n"
    << "    A[j * N + j] = inv_d;\n"
    << "    for (int i = j + 1; i < N; ++i) {\n"
    << "      S s = A[i * N + j];\n"
    << "      for (int k = 0; k < j; ++k) s -= A[i * N + k] * A[j * N + k] * d[k];\n"
    << "      A[i * N + j] = s * inv_d;\n"
    << "    }\n"
    << "  }\n}\n\n"
    << "// Solves (L D Lᵀ) x = b in place, with the factor from ldlt_factor.\n"
    << "template <int N, typename S>\ninline void ldlt_solve(const S* A, S* x) {\n"
    << "  for (int i = 0; i < N; ++i)\n"
    << "    for (int k = 0; k < i; ++k) x[i] -= A[i * N + k] * x[k];\n"
    << "  for (int i = 0; i < N; ++i) x[i] *= A[i * N + i];\n"
    << "  for (int i = N - 1; i >= 0; --i)\n"
    << "    for (int k = i + 1; k < N; ++k) x[i] -= A[k * N + i] * x[k];\n"
    << "}\n\n}  // namespace\n\n";
  c << em.c.str();
  c << "// Instantiations for double and float.\n";
  for (const char* scalar : {"double", "float"}) {
    for (std::string sig : em.instantiations) {
      std::string s = "template " + sig;
      // Replace the scalar template parameter S by the concrete type.
      std::string r;
      for (size_t i = 0; i < s.size(); ++i) {
        bool word_s = s[i] == 'S' && (i == 0 || !(std::isalnum(static_cast<unsigned char>(s[i - 1])) || s[i - 1] == '_')) &&
                      (i + 1 == s.size() || !(std::isalnum(static_cast<unsigned char>(s[i + 1])) || s[i + 1] == '_'));
        if (word_s) r += scalar; else r += s[i];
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
};

}  // namespace bipedlqr::generated

#endif  // BIPEDLQR_GENERATED_VARIANT_REGISTRY_H
)";
  const std::string id = cpp_identifier(table.name);
  r.header = "// Generated by bipedgen " + std::string(kGeneratorVersion) + " from the link table " + opt.link_table_label +
             "\n// (model '" + table.name + "', FNV-1a 64 " + table.content_hash + "). Do not edit.\n#pragma once\n\n" +
             "#include \"variant_registry.h\"\n\nnamespace bipedlqr::generated::" + id +
             " {\n\n/// Every variant emitted for this model.\nconst Model& model();\n\n}  // namespace bipedlqr::generated::" +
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
  c << "\nconst Variant kVariants[] = {\n";
  for (const auto& v : variants) {
    const std::string& n = v.spec.name;
    const bool hp = !v.params.empty();
    auto P = [&](const char* name) { return hp ? std::string("const double* ") + name : std::string("const double*"); };
    std::string pa = hp ? ", p" : "";
    const char* kind = v.spec.kind == VariantKind::Full ? "full" : v.spec.kind == VariantKind::Free ? "free" : "locked";
    std::string phase = n.substr(0, n.find("_ssp") + 4);
    c << "    {\"" << n << "\", \"" << phase << "\", VariantKind::" << kind << ", " << v.num_q << ", " << v.num_u << ", "
      << v.params.size() << ", " << v.passive.size() << ", " << v.points.size() << ", " << v.links.size() << ",\n";
    c << "     " << n << "::coordinate_names, " << n << "::input_names, " << n << "::input_coordinates, " << n << "_passive, "
      << n << "::param_names, " << n << "::point_names, " << n << "::link_names,\n";
    std::string ops;
    for (const auto& f : v.functions) ops += (ops.empty() ? "" : " ") + f.name + "=" + std::to_string(f.ops.total());
    c << "     \"" << ops << "\",\n";
    c << "     [](const double* q, " << P("p") << ", double* D) { " << n << "::mass_matrix(q" << pa << ", D); },\n";
    c << "     [](const double* q, " << P("p") << ", double* dD) { " << n << "::mass_matrix_partials(q" << pa << ", dD); },\n";
    c << "     [](const double* q, const double* qd, " << P("p") << ", double* C) { " << n << "::coriolis_matrix(q, qd" << pa << ", C); },\n";
    c << "     [](const double* q, " << P("p") << ", double* g) { " << n << "::gravity(q" << pa << ", g); },\n";
    c << "     [](const double* q, const double* qd, " << P("p") << ", double* b) { " << n << "::bias(q, qd" << pa << ", b); },\n";
    c << "     [](const double* q, const double* qd, const double* qdd, " << P("p") << ", double* tau) { " << n
      << "::inverse_dynamics(q, qd, qdd" << pa << ", tau); },\n";
    c << "     [](const double* q, const double* qd, const double* u, " << P("p") << ", double* qdd) { " << n
      << "::forward_dynamics(q, qd, u" << pa << ", qdd); },\n";
    c << "     [](const double* q, const double* qd, const double* u, " << P("p") << ", double* A, double* B) { " << n
      << "::dynamics_jacobian(q, qd, u" << pa << ", A, B); },\n";
    c << "     [](const double* q, const double* qd, " << P("p") << ") { return " << n << "::kinetic_energy(q, qd" << pa << "); },\n";
    c << "     [](const double* q, " << P("p") << ") { return " << n << "::potential_energy(q" << pa << "); },\n";
    c << "     [](const double* q, " << P("p") << ", double* P) { " << n << "::joint_positions(q" << pa << ", P); },\n";
    c << "     [](const double* q, " << P("p") << ", double* E) { " << n << "::link_endpoints(q" << pa << ", E); },\n";
    c << "     [](const double* q, " << P("p") << ", double* com) { " << n << "::center_of_mass(q" << pa << ", com); },\n";
    if (v.has_reduced)
      c << "     [](const double* q, const double* qd, " << P("p") << ", double* Dbar, double* bbar, double* dDbar, "
        << "double* dbbar_dq, double* dbbar_dqd) { " << n << "::reduced_model(q, qd" << pa
        << ", Dbar, bbar, dDbar, dbbar_dq, dbbar_dqd); }},\n";
    else
      c << "     nullptr},\n";
  }
  c << "};\n\n}  // namespace\n\nconst Model& model() {\n  static const Model m{\"" << table.name << "\", \"" << opt.link_table_label
    << "\", \"" << table.content_hash << "\", kVariants, " << variants.size() << "};\n  return m;\n}\n\n}  // namespace bipedlqr::generated::"
    << id << "\n";
  r.source = c.str();
  return r;
}

}  // namespace bipedlqr::gen
