// Sums over the kernel's body tree (internal to generator/emit): joint-space matrices and vectors
// from their body-frame counterparts through T (the map from joint rates to body rates), each
// partial sum named once so that no expression grows with the size of a subtree.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "generator/emit/function_builder.h"
#include "generator/emit/kernel_model.h"

namespace bipedlqr::gen {

// Tᵀ E T over the kernel's body tree (E in the body frame, n×n row-major): (E T)_Gj = E_Gj + Σ_{c
// child of j} (E T)_Gc, then (Tᵀ E T)_ij = (E T)_ij + Σ_{c child of i} (Tᵀ E T)_cj. Each partial sum of
// two or more terms becomes a named temporary, appended to `temps` as it is first needed, so that no
// expression is flattened into the sum over a whole subtree.
class Congruence {
 public:
  Congruence(FunctionBuilder& fb, const KernelModel& km, std::vector<Expr> body, std::string tag, NamedTemps& temps)
      : fb_(fb), km_(km), E_(std::move(body)), tag_(std::move(tag)), temps_(temps), n_(km.n) {}
  /// (E T)_Gj.
  Expr right(int G, int j) {
    return memo(right_, G, j, "X", [&] {
      std::vector<Expr> t{E_[G * n_ + j]};
      for (int c : km_.body_children[j]) t.push_back(right(G, c));
      return t;
    });
  }
  /// (Tᵀ E T)_ij.
  Expr both(int i, int j) {
    return memo(both_, i, j, "Y", [&] {
      std::vector<Expr> t{right(i, j)};
      for (int c : km_.body_children[i]) t.push_back(both(c, j));
      return t;
    });
  }

 private:
  Expr memo(std::map<std::pair<int, int>, Expr>& cache, int a, int b, const char* kind,
            const std::function<std::vector<Expr>()>& terms);
  FunctionBuilder& fb_;
  const KernelModel& km_;
  std::vector<Expr> E_;
  std::string tag_;
  NamedTemps& temps_;
  int n_;
  std::map<std::pair<int, int>, Expr> right_, both_;
};

// (Tᵀ v)_i = v_i + Σ_{c child of i} (Tᵀ v)_c as expressions, with named temporaries as above.
std::vector<Expr> subtree_exprs(FunctionBuilder& fb, const KernelModel& km, const std::vector<Expr>& v,
                                const std::string& tag, NamedTemps& temps);

}  // namespace bipedlqr::gen
