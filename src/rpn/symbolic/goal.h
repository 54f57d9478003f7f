#pragma once
// Atoms, goals (conjunctions of atoms), symbolic states and the 3-class goal tensors of
// docs/decisions.md S3: class 0 = False, 1 = True, 2 = Null (not part of the goal); the one-hot
// form is [E x P x 3] in channel order (False, True, Null), row-major entity -> predicate -> class.

#include <compare>
#include <cstdint>
#include <span>
#include <vector>

#include "rpn/base/result.h"
#include "rpn/symbolic/domain.h"

namespace rpn::symbolic {

inline constexpr uint8_t kFalse = 0;
inline constexpr uint8_t kTrue = 1;
inline constexpr uint8_t kNull = 2;

struct Atom {
  EntityId entity = 0;
  PredicateId predicate = 0;
  bool value = true;

  // Canonical order: entity, then predicate, then value.
  auto operator<=>(const Atom&) const = default;
};

// A symbolic state: one truth value per (entity, predicate) cell, row-major [E x P], 0/1.
using SymbolicState = std::vector<uint8_t>;

// A conjunction of atoms, kept in canonical order (entity, then predicate), at most one atom per
// cell. Construct through Goal::make (validates) or decode from a tensor.
class Goal {
 public:
  Goal() = default;

  // Sorts into canonical order. Errors: an atom outside the domain, a duplicate atom, or two
  // atoms on one cell with opposite values (a contradiction).
  static Result<Goal> make(const Domain& domain, std::vector<Atom> atoms);

  const std::vector<Atom>& atoms() const { return atoms_; }
  bool empty() const { return atoms_.empty(); }
  size_t size() const { return atoms_.size(); }
  bool contains(const Atom& a) const;
  auto operator<=>(const Goal&) const = default;

  // True when every atom matches `state` ([E x P]); the empty goal holds everywhere.
  bool holds(const SymbolicState& state, const Domain& domain) const;

  // Classes [E x P] in {0, 1, 2}.
  std::vector<uint8_t> to_classes(const Domain& domain) const;
  // The value array V[E x P] (1 where the atom is True) and mask M[E x P] (1 where an atom is).
  std::vector<uint8_t> to_values(const Domain& domain) const;
  std::vector<uint8_t> to_mask(const Domain& domain) const;
  // One-hot [E x P x 3] floats.
  std::vector<float> to_one_hot(const Domain& domain) const;

  // Inverse of to_classes. Precondition: classes.size() == E*P, every entry in {0,1,2}.
  static Goal from_classes(const Domain& domain, std::span<const uint8_t> classes);
  // From V and M arrays: class 1 if V > 0.5 else 0, then Null where M < 0.5 (net.py rule).
  static Goal from_values_mask(const Domain& domain, std::span<const uint8_t> values,
                               std::span<const uint8_t> mask);
  // Decodes a one-hot (or any [E x P x 3] scores): value = channel 1, mask = 1 - channel 2,
  // an atom wherever mask > 0.5 (S3).
  static Goal from_one_hot(const Domain& domain, std::span<const float> one_hot);

 private:
  std::vector<Atom> atoms_;
};

// One-hot [E x P x 3] of a class array [E x P].
std::vector<float> classes_to_one_hot(std::span<const uint8_t> classes);

}  // namespace rpn::symbolic
