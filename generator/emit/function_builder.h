// The builder of one kernel function's body (internal to generator/emit): the symbols of the
// kernel's inputs (q̇, q̈, the parameters, the body rates ω and α), the trig table, TrigPolys turned
// into expressions, and the CSE printer that prints the body once it is complete.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "generator/emit/cse_printer.h"
#include "generator/emit/kernel_model.h"
#include "generator/emit/trig_table.h"
#include "generator/symbolic/expr.h"
#include "generator/symbolic/trig_poly.h"

namespace bipedlqr::gen {

using sym::Expr;
using sym::Trig;
using sym::TrigPoly;

/// Assignments a kernel prints before its outputs: (declaration, value), e.g. ("const S X_1_2", e).
using NamedTemps = std::vector<std::pair<std::string, Expr>>;

class FunctionBuilder {
 public:
  explicit FunctionBuilder(const KernelModel& km) : km_(km), trig_(pool_, km.angle_text) {}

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
  /// cos or sin of an integer combination of the phase's coordinates (the trig table's symbol).
  Expr trig(Trig kind, const std::vector<int>& combo) {
    std::vector<std::int8_t> c(combo.begin(), combo.end());
    return trig_.value(kind, c);
  }

  /// The TrigPoly as an expression, grouped by trig factor or by monomial, whichever has fewer groups.
  Expr to_expr(const TrigPoly& p0);

  /// Starts the body: the trig table for everything registered so far, then the assignments.
  CsePrinter& begin();
  CsePrinter& printer() { return *printer_; }

 private:
  // The body rates in use and their inner bodies': w<k> = w<inner> + qd[k] from the foot outward.
  void emit_rates(std::set<int> used, const std::string& name, const std::string& input);

  std::set<int> used_omega_, used_alpha_;
  bool alpha_from_qdd_ = false;
  const KernelModel& km_;
  sym::Pool pool_;
  TrigTable trig_;
  std::map<int, std::string> text_;
  std::unique_ptr<CsePrinter> printer_;
};

/// The body-frame entries of a matrix of TrigPolys as expressions.
std::vector<Expr> body_exprs(FunctionBuilder& fb, const std::vector<TrigPoly>& m);

/// Whether code calls sin( or cos( itself (not through sin_cos), and so needs `using std::sin/cos`.
bool calls_plain_trig(const std::string& code);

/// `(void)name;` for each `  const S name = ...;` at function scope whose name is not read again.
std::string unused_locals(const std::string& code);

}  // namespace bipedlqr::gen
