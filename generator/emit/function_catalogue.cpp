#include "generator/emit/function_catalogue.h"

#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "generator/emit/body_frame.h"
#include "generator/emit/cse_printer.h"
#include "generator/emit/emit_util.h"
#include "generator/emit/function_builder.h"
#include "generator/emit/newton_euler.h"
#include "generator/emit/tree_sums.h"
#include "generator/emit/unrolled_ldlt.h"
#include "generator/symbolic/expr.h"

namespace bipedlqr::gen {

namespace {

// The kernels that do not depend on which joints have a motor (see SharedKernels).
bool input_independent(const std::string& name) {
  return name != "forward_dynamics" && name != "dynamics_jacobian" && name != "reduced_model";
}

struct Emitter {
  const LinkTable& table;
  const SupportPhase& phase;
  const VariantSpec& spec;
  const EmitOptions& opt;
  const KernelModel& km;
  const SharedKernels* reuse;
  SharedKernels* record;
  std::ostringstream h, c;
  std::vector<EmittedFunction> functions;

  // A shared kernel's text, if `reuse` has it: appended as printed, and true.
  bool reused(const std::string& name) {
    if (!reuse || !input_independent(name)) return false;
    const auto it = reuse->functions.find(name);
    if (it == reuse->functions.end()) return false;
    append(name, it->second);
    return true;
  }
  void append(const std::string& name, const PrintedFunction& f) {
    h << f.declaration;
    c << f.definition;
    functions.push_back({name, f.ops});
    instantiations.push_back(f.signature);
  }

  // Emits the alternative that prints the fewest operations (the first on a tie).
  // Returns the index of the alternative emitted.
  std::size_t function(const std::string& doc, const std::string& signature, const std::string& name,
                       const std::vector<std::function<void(FunctionBuilder&)>>& bodies) {
    if (reused(name)) return 0;
    std::unique_ptr<FunctionBuilder> best;
    std::size_t chosen = 0;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      auto fb = std::make_unique<FunctionBuilder>(km);
      bodies[i](*fb);
      if (!best || fb->printer().ops().total() < best->printer().ops().total()) best = std::move(fb), chosen = i;
    }
    finish_function(doc, signature, name, *best);
    return chosen;
  }
  void function(const std::string& doc, const std::string& signature, const std::string& name,
                const std::function<void(FunctionBuilder&)>& body) {
    if (reused(name)) return;
    FunctionBuilder fb(km);
    body(fb);
    finish_function(doc, signature, name, fb);
  }
  void finish_function(const std::string& doc, const std::string& signature, const std::string& name,
                       FunctionBuilder& fb) {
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
    PrintedFunction f;
    f.declaration = "/// " + doc + "\ntemplate <typename S>\n" + signature + ";\n\n";
    f.definition = "template <typename S>\n" + signature + " {\n" +
                   (calls_plain_trig(text) ? "  using std::cos;\n  using std::sin;\n" : "") + guards + text + "}\n\n";
    f.signature = signature;
    f.ops = fb.printer().ops();
    append(name, f);
    if (record && input_independent(name)) record->functions[name] = std::move(f);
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
        // D, b and their derivatives in joint space, from the body frame through T (see Congruence).
        std::vector<std::pair<std::string, Expr>> a;
        std::vector<bool> zero_D(n * n);
        auto idx = [](int i) { return std::to_string(i); };
        Congruence D(fb, km, body_exprs(fb, bf.M), "", a);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            Expr e = D.both(i, j);
            zero_D[i * n + j] = e == fb.pool().zero();
            a.push_back({"D[" + idx(i * n + j) + "]", e});
          }
        const std::vector<Expr> b = subtree_exprs(fb, km, body_exprs(fb, bf.b), "bq", a);
        for (int i = 0; i < n; ++i) a.push_back({"b[" + idx(i) + "]", b[i]});
        for (int k = 0; k < na; ++k) {
          Congruence dD(fb, km, body_exprs(fb, bf.mass_partial(act[k])), "d" + idx(k), a);
          for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) a.push_back({"dD[" + idx((k * n + i) * n + j) + "]", dD.both(i, j)});
        }
        // ∂b/∂q_k = Tᵀ ∂b_body/∂q_k (ω = T q̇ does not depend on q); ∂b/∂q̇ = Tᵀ (∂b_body/∂ω) T.
        std::vector<TrigPoly> dw;
        for (int G = 0; G < n; ++G)
          for (int H = 0; H < n; ++H) dw.push_back(bf.b[G].diff_var(bf.omega_var(H)));
        Congruence dbd(fb, km, body_exprs(fb, dw), "w", a);
        for (int k = 0; k < na; ++k) {
          std::vector<TrigPoly> dq;
          for (const TrigPoly& e : bf.b) dq.push_back(bf.diff_coordinate(e, act[k]));
          const std::vector<Expr> db = subtree_exprs(fb, km, body_exprs(fb, dq), "bq" + idx(k), a);
          for (int i = 0; i < n; ++i) {
            a.push_back({"db[" + idx(k * n + i) + "]", db[i]});
            a.push_back({"dbd[" + idx(k * n + i) + "]", dbd.both(i, act[k])});
          }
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
  auto idx = [](int i) { return std::to_string(i); };

  // Every kernel is printed from the body frame; the joint-space ones map it back through T. A free
  // variant takes its full variant's (the same bodies); the full variant keeps its frame, with its
  // own copy of the kernel model the frame refers to, for them.
  std::unique_ptr<BodyFrame> own_frame;
  const BodyFrame* frame = nullptr;
  if (reuse && reuse->frame) {
    frame = reuse->frame.get();
  } else if (record) {
    record->model = std::make_unique<KernelModel>(km);
    record->frame = std::make_unique<BodyFrame>(phase, *record->model);
    frame = record->frame.get();
  } else {
    own_frame = std::make_unique<BodyFrame>(phase, km);
    frame = own_frame.get();
  }
  const BodyFrame& bf = *frame;

  // A symmetric joint-space matrix Tᵀ E T: its lower triangle assigned, the upper mirrored.
  auto symmetric_congruence =
      [&](FunctionBuilder& fb, const std::vector<TrigPoly>& body, const std::string& tag, const std::string& target,
          int offset, std::vector<std::pair<std::string, Expr>>& assignments, std::vector<std::string>& mirror_lines) {
        Congruence t(fb, km, body_exprs(fb, body), tag, assignments);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j <= i; ++j)
            assignments.push_back({target + "[" + idx(offset + i * n + j) + "]", t.both(i, j)});
        for (int i = 0; i < n; ++i)
          for (int j = i + 1; j < n; ++j)
            mirror_lines.push_back(target + "[" + idx(offset + i * n + j) + "] = " + target + "[" +
                                   idx(offset + j * n + i) + "];");
      };

  function("D(q): mass matrix, num_q×num_q row-major, kg·m² (thesis eq. 9). D = Tᵀ M T from the body frame.",
           "void mass_matrix(const S* q" + P + ", S* D)", "mass_matrix", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             std::vector<std::string> mirror;
             symmetric_congruence(fb, bf.M, "", "D", 0, a, mirror);
             CsePrinter& pr = fb.begin();
             pr.assign(a);
             for (const std::string& l : mirror) pr.line(l);
           });

  function("∂D/∂q_k: num_q matrices of num_q×num_q, dD[k*num_q*num_q + i*num_q + j] = ∂D_ij/∂q_k.",
           "void mass_matrix_partials(const S* q" + P + ", S* dD)", "mass_matrix_partials", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             std::vector<std::string> mirror;
             for (int k = 0; k < n; ++k) {
               symmetric_congruence(fb, bf.mass_partial(k), idx(k), "dD", k * n * n, a, mirror);
             }
             CsePrinter& pr = fb.begin();
             pr.assign(a);
             for (const std::string& l : mirror) pr.line(l);
           });

  function(
      "C(q, q̇): Coriolis and centripetal matrix from the Christoffel symbols, num_q×num_q row-major "
      "(so that Ḋ − 2C is skew-symmetric). C = Tᵀ C_body T from the body frame.",
      "void coriolis_matrix(const S* q, const S* qd" + P + ", S* C)", "coriolis_matrix", [&](FunctionBuilder& fb) {
        std::vector<std::pair<std::string, Expr>> a;
        Congruence t(fb, km, body_exprs(fb, bf.C), "", a);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) a.push_back({"C[" + idx(i * n + j) + "]", t.both(i, j)});
        fb.begin().assign(a);
      });

  // Bias, inverse and forward dynamics and the dynamics Jacobian are printed in the body frame.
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

  function("g(q) = ∂V/∂q: gravity torques, num_q, N·m (thesis eq. 11).", "void gravity(const S* q" + P + ", S* g)",
           "gravity", [&](FunctionBuilder& fb) {
             std::vector<std::pair<std::string, Expr>> a;
             std::vector<bool> zero;
             named_vector(
                 fb, "g_body", [&](int G) { return fb.to_expr(bf.g[G]); }, a, zero);
             CsePrinter& pr = fb.begin();
             pr.line("// Body frame: g_body = T⁻ᵀ g, then g = Tᵀ g_body.");
             pr.assign(a);
             subtree_sums(pr, "g", "g_body", zero);
           });

  // The recursive Newton–Euler form of a joint-space vector, printed into `target`.
  auto newton_euler_body = [&](const std::string& target, bool with_acceleration) {
    return [&, target, with_acceleration](FunctionBuilder& fb) {
      if (with_acceleration) fb.define_alpha_from_qdd();
      std::vector<std::pair<std::string, Expr>> a;
      const std::vector<Expr> tau = newton_euler(fb, km, phase, with_acceleration, a);
      for (int i = 0; i < n; ++i) a.push_back({target + "[" + idx(i) + "]", tau[i]});
      CsePrinter& pr = fb.begin();
      pr.line("// Recursive Newton–Euler over the links (w, a: absolute angular velocities and accelerations;");
      pr.line("// ax, ay: acceleration of a link's inner joint, gravity included; Fx, Fy, N: force and moment there).");
      pr.assign(a);
    };
  };

  function("b(q, q̇) = C(q, q̇) q̇ + g(q): bias torques, num_q, N·m (thesis eq. 25).",
           "void bias(const S* q, const S* qd" + P + ", S* b)", "bias",
           {[&](FunctionBuilder& fb) {
              std::vector<std::pair<std::string, Expr>> a;
              std::vector<bool> zero;
              named_vector(
                  fb, "b_body", [&](int g) { return fb.to_expr(bf.b[g]); }, a, zero);
              CsePrinter& pr = fb.begin();
              pr.line("// Body frame (w: absolute angular velocities): b_body = T⁻ᵀ b, then b = Tᵀ b_body.");
              pr.assign(a);
              subtree_sums(pr, "b", "b_body", zero);
            },
            newton_euler_body("b", false)});

  function(
      "τ = D(q) q̈ + C(q, q̇) q̇ + g(q): generalized torques on every coordinate, num_q, N·m (eq. 8).",
      "void inverse_dynamics(const S* q, const S* qd, const S* qdd" + P + ", S* tau)", "inverse_dynamics",
      {[&](FunctionBuilder& fb) {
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
       },
       newton_euler_body("tau", true)});

  // M (lower triangle) and f = T⁻ᵀ (B u − b) in the body frame, with its straight-line LDLᵀ.
  struct BodySystem {
    std::vector<std::pair<std::string, Expr>> assign;
    std::vector<bool> zero_M, zero_f;
    std::unique_ptr<UnrolledLdlt> ldlt;
    std::vector<std::string> f, a_target, a_ref;
  };
  // b_body from the body-frame sums, or (newton_euler_bias) from the recursive Newton–Euler bias
  // mapped into the body frame, b_body = T⁻ᵀ b: (T⁻ᵀ b)_G = b_G − Σ_{c child of G} b_c.
  auto body_system = [&](FunctionBuilder& fb, bool newton_euler_bias) {
    auto s = std::make_unique<BodySystem>();
    std::vector<Expr> minus_b_body(n);  // −b_body
    if (newton_euler_bias) {
      const std::vector<Expr> b = newton_euler(fb, km, phase, false, s->assign);
      for (int g = 0; g < n; ++g) {
        std::vector<Expr> t{fb.pool().neg(b[g])};
        for (int c : km.body_children[g]) t.push_back(b[c]);
        minus_b_body[g] = fb.pool().add(t);
      }
    }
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
          std::vector<Expr> t{newton_euler_bias ? minus_b_body[g] : fb.to_expr(-1.0 * bf.b[g])};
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

  // The bias of the body system from the body-frame sums or from Newton–Euler, whichever is shorter.
  bool newton_euler_bias = false;
  auto forward_body = [&](bool with_newton_euler) {
    return [&, with_newton_euler](FunctionBuilder& fb) {
      auto s = body_system(fb, with_newton_euler);
      CsePrinter& pr = fb.begin();
      print_body_solve(pr, *s);
      for (int i = 0; i < n; ++i)
        pr.line("qdd[" + idx(i) + "] = " + inner_minus(a_at, i) + ";",
                OpCount{km.body_parent[i] >= 0 ? 1 : 0, 0, 0, 0});
    };
  };
  newton_euler_bias =
      function(
          "q̈ = D(q)⁻¹ (B u − b(q, q̇)): forward dynamics, num_q, rad/s²; u has num_u motor torques (N·m) on "
          "input_coordinates. Solved in the body frame (absolute link angles): M = T⁻ᵀ D T⁻¹ ≻ 0 is factored as "
          "LDLᵀ.",
          "void forward_dynamics(const S* q, const S* qd, const S* u" + P + ", S* qdd)", "forward_dynamics",
          {forward_body(false), forward_body(true)}) == 1;

  function(
      "A = ∂f/∂x (num_x×num_x) and B = ∂f/∂u (num_x×num_u), row-major, of x' = f(x, u) = [q̇; q̈] at "
      "x = [q; q̇]. In the body frame (M a = f as in forward_dynamics, φ = T q, ω = T q̇): "
      "∂a/∂φ_h = −M⁻¹(∂M/∂φ_h a + ∂b_body/∂φ_h), ∂a/∂ω_h = −M⁻¹ ∂b_body/∂ω_h, ∂a/∂u = M⁻¹ T⁻ᵀ B; "
      "∂q̈/∂q = T⁻¹ (∂a/∂φ) T, ∂q̈/∂q̇ = T⁻¹ (∂a/∂ω) T, ∂q̈/∂u = T⁻¹ ∂a/∂u.",
      "void dynamics_jacobian(const S* q, const S* qd, const S* u" + P + ", S* A, S* B)", "dynamics_jacobian",
      [&](FunctionBuilder& fb) {
        auto s = body_system(fb, newton_euler_bias);
        // Right-hand sides, column-major: −(∂M/∂φ_h a + ∂b_body/∂φ_h), then −∂b_body/∂ω_h.
        std::vector<std::pair<std::string, Expr>> cols;
        for (int h = 0; h < n; ++h)
          for (int g = 0; g < n; ++g) {
            TrigPoly t = bf.diff_angle(bf.b[g], h);
            for (int j = 0; j < n; ++j)  // M_gj depends on φ_g and φ_j alone
              if (h == g || j == h) t += bf.diff_angle(bf.M[g * n + j], h) * bf.alpha(j);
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
             Expr e = fb.to_expr(bf.kinetic_energy);  // ½ ωᵀ M ω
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

  // What a step-to-step transition needs: the swing foot's and the centre of mass's Jacobians in this
  // variant's coordinates (∂/∂ of the same TrigPolys joint_positions and center_of_mass print), and the
  // total mass. With them the extended model on q_e = (q, x, y), (x, y) the stance foot's position, is
  // D_e = [[D, m J_cᵀ], [m J_c, m I₂]] and the swing foot's Jacobian E = [J_s, I₂].
  auto jacobian_rows = [&](FunctionBuilder& fb, const TrigPoly& x, const TrigPoly& y, const Expr* scale) {
    std::vector<std::pair<std::string, Expr>> a;
    for (int row = 0; row < 2; ++row)
      for (int k = 0; k < n; ++k) {
        Expr e = fb.to_expr((row == 0 ? x : y).diff_angle(km.coord[k]));
        a.push_back({"J[" + idx(row * n + k) + "]", scale ? fb.pool().mul(e, *scale) : e});
      }
    return a;
  };
  function(
      "J_s = ∂p_swing/∂q (2×num_q, row-major: row 0 x, row 1 y; m/rad): the Jacobian of the swing foot's "
      "position, the last point of joint_positions, with the stance foot pinned.",
      "void swing_foot_jacobian(const S* q" + P + ", S* J)", "swing_foot_jacobian", [&](FunctionBuilder& fb) {
        auto a = jacobian_rows(fb, phase.point_x.back(), phase.point_y.back(), nullptr);
        fb.begin().assign(a);
      });
  function(
      "J_c = ∂com/∂q (2×num_q, row-major: row 0 x, row 1 y; m/rad): the Jacobian of center_of_mass, the stance "
      "foot pinned.",
      "void com_jacobian(const S* q" + P + ", S* J)", "com_jacobian", [&](FunctionBuilder& fb) {
        Expr inv = fb.pool().pow(fb.to_expr(*phase.total_mass), -1);
        auto a = jacobian_rows(fb, *phase.mass_moment_x, *phase.mass_moment_y, &inv);
        fb.begin().assign(a);
      });
  function("Total mass of the biped, kg.", "S total_mass(" + std::string(P.empty() ? "" : "const S* p") + ")",
           "total_mass", [&](FunctionBuilder& fb) {
             Expr e = fb.to_expr(*phase.total_mass);
             CsePrinter& pr = fb.begin();
             pr.assign({{"const S m", e}});
             pr.line("return m;");
           });
}

}  // namespace

KernelFunctions emit_kernel_functions(const LinkTable& table, const SupportPhase& phase, const VariantSpec& spec,
                                      const EmitOptions& opt, const KernelModel& km, const SharedKernels* reuse,
                                      SharedKernels* record) {
  Emitter em{table, phase, spec, opt, km, reuse, record, {}, {}, {}, {}};
  em.emit_all();
  return {em.h.str(), em.c.str(), em.functions, em.instantiations};
}

}  // namespace bipedlqr::gen
