#pragma once
// The fixed symbolic model of a domain: object types, objects, predicates and entities.
// Built once, shared const (std::shared_ptr<const Domain>); states and goals are dense arrays
// indexed by it. Hot paths use integer ids; names appear only when parsing or printing.
//
// Entity layout (docs/decisions.md S4): entity i < N is object i; when the domain has a binary
// predicate, the ordered pair (i, j) (self pairs included) follows at row N + i*N + j, so
// E = N (no binary predicate) or E = N + N*N.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rpn/base/result.h"

namespace rpn::symbolic {

using ObjectId = int32_t;
using EntityId = int32_t;
using PredicateId = int32_t;
using TypeId = int32_t;

struct PredicateDef {
  std::string name;  // text name in goals, the paper's notation: "Open", "On"
  std::string code;  // the reference's name: "is_open", "on" (informational)
  int arity = 1;     // 1 (object entity) or 2 (ordered object pair entity)
};

struct ObjectDef {
  std::string name;  // unique: "door_red", "plate_0"
  std::string type;  // one of DomainSpec::types: "door"
};

// What a Domain is built from. A JSON file with the same fields can be loaded with
// Domain::from_json (used by `rpn goal --domain-file`).
struct DomainSpec {
  std::string name;                        // "doorkey", "roomgoal", "kitchen"
  std::vector<std::string> types;          // unique
  std::vector<ObjectDef> objects;          // entity order
  std::vector<PredicateDef> predicates;    // predicate axis order
};

class Domain {
 public:
  // Validates the spec: names unique and non-empty identifiers, types declared, arities 1 or 2,
  // at least one object and predicate.
  static Result<std::shared_ptr<const Domain>> create(DomainSpec spec);
  // {"name": ..., "types": [...], "objects": [{"name":..,"type":..}],
  //  "predicates": [{"name":..,"code":..,"arity":..}]}; unknown keys are errors.
  static Result<std::shared_ptr<const Domain>> from_json(std::string_view text);

  const std::string& name() const { return spec_.name; }
  const DomainSpec& spec() const { return spec_; }

  int num_objects() const { return static_cast<int>(spec_.objects.size()); }      // N
  int num_predicates() const { return static_cast<int>(spec_.predicates.size()); }  // P
  int num_entities() const { return num_entities_; }                                 // E
  int num_cells() const { return num_entities_ * num_predicates(); }                 // E*P
  bool has_pair_entities() const { return num_entities_ > num_objects(); }

  const ObjectDef& object(ObjectId o) const { return spec_.objects[static_cast<size_t>(o)]; }
  const PredicateDef& predicate(PredicateId p) const {
    return spec_.predicates[static_cast<size_t>(p)];
  }
  TypeId object_type(ObjectId o) const { return object_types_[static_cast<size_t>(o)]; }

  // Entity ids. Precondition: valid object ids; pair_entity needs has_pair_entities().
  EntityId unary_entity(ObjectId o) const { return o; }
  EntityId pair_entity(ObjectId a, ObjectId b) const {
    return num_objects() + a * num_objects() + b;
  }
  bool is_pair(EntityId e) const { return e >= num_objects(); }
  // The objects of an entity: {o} or {a, b}.
  std::vector<ObjectId> entity_objects(EntityId e) const;
  // "door_red" or "tomato, pot".
  std::string entity_name(EntityId e) const;

  // Cell index of (entity, predicate) in a row-major [E x P] array.
  int cell(EntityId e, PredicateId p) const { return e * num_predicates() + p; }

  std::optional<ObjectId> find_object(std::string_view name) const;
  // By text name ("Open"), case-sensitive; the code name ("is_open") is accepted too.
  std::optional<PredicateId> find_predicate(std::string_view name) const;
  std::optional<TypeId> find_type(std::string_view name) const;

  // Comma-separated valid names, for error messages.
  std::string object_names() const;
  std::string predicate_names() const;

 private:
  explicit Domain(DomainSpec spec);
  DomainSpec spec_;
  std::vector<TypeId> object_types_;
  int num_entities_ = 0;
};

using DomainPtr = std::shared_ptr<const Domain>;

}  // namespace rpn::symbolic
