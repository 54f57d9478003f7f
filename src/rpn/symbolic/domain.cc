#include "rpn/symbolic/domain.h"

#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace rpn::symbolic {

namespace {

bool is_identifier(std::string_view s) {
  if (s.empty()) return false;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
    const bool digit = c >= '0' && c <= '9';
    if (!(alpha || (digit && i > 0))) return false;
  }
  return true;
}

std::string join_names(const auto& items, auto get) {
  std::string out;
  for (const auto& it : items) {
    if (!out.empty()) out += ", ";
    out += get(it);
  }
  return out;
}

}  // namespace

Domain::Domain(DomainSpec spec) : spec_(std::move(spec)) {
  bool binary = false;
  for (const auto& p : spec_.predicates) binary = binary || p.arity == 2;
  const int n = static_cast<int>(spec_.objects.size());
  num_entities_ = binary ? n + n * n : n;
  for (const auto& o : spec_.objects) {
    for (size_t t = 0; t < spec_.types.size(); ++t) {
      if (spec_.types[t] == o.type) object_types_.push_back(static_cast<TypeId>(t));
    }
  }
}

Result<DomainPtr> Domain::create(DomainSpec spec) {
  if (spec.name.empty()) return Error{"domain: the name is empty"};
  if (spec.objects.empty()) return Error{fmt::format("domain '{}': no objects", spec.name)};
  if (spec.predicates.empty()) return Error{fmt::format("domain '{}': no predicates", spec.name)};
  std::set<std::string> seen;
  for (const auto& t : spec.types) {
    if (!is_identifier(t) || !seen.insert("type:" + t).second) {
      return Error{fmt::format("domain '{}': type '{}' is empty, not an identifier or repeated",
                               spec.name, t)};
    }
  }
  for (const auto& o : spec.objects) {
    if (!is_identifier(o.name) || !seen.insert("object:" + o.name).second) {
      return Error{fmt::format("domain '{}': object '{}' is not an identifier or is repeated",
                               spec.name, o.name)};
    }
    if (!seen.count("type:" + o.type)) {
      return Error{fmt::format("domain '{}': object '{}' has undeclared type '{}'", spec.name,
                               o.name, o.type)};
    }
  }
  for (const auto& p : spec.predicates) {
    if (!is_identifier(p.name) || !seen.insert("predicate:" + p.name).second) {
      return Error{fmt::format("domain '{}': predicate '{}' is not an identifier or is repeated",
                               spec.name, p.name)};
    }
    if (p.arity != 1 && p.arity != 2) {
      return Error{fmt::format("domain '{}': predicate '{}' has arity {}; only 1 and 2 exist",
                               spec.name, p.name, p.arity)};
    }
  }
  return DomainPtr(new Domain(std::move(spec)));
}

Result<DomainPtr> Domain::from_json(std::string_view text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return Error{fmt::format("domain file: invalid JSON at byte {}", e.byte)};
  }
  if (!j.is_object()) return Error{"domain file: expected a JSON object"};
  DomainSpec spec;
  try {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "name") {
        spec.name = it.value().get<std::string>();
      } else if (it.key() == "types") {
        spec.types = it.value().get<std::vector<std::string>>();
      } else if (it.key() == "objects") {
        for (const auto& o : it.value()) {
          for (auto f = o.begin(); f != o.end(); ++f) {
            if (f.key() != "name" && f.key() != "type") {
              return Error{fmt::format("domain file: unknown object key '{}'", f.key())};
            }
          }
          spec.objects.push_back({o.at("name").get<std::string>(), o.at("type").get<std::string>()});
        }
      } else if (it.key() == "predicates") {
        for (const auto& p : it.value()) {
          PredicateDef d;
          for (auto f = p.begin(); f != p.end(); ++f) {
            if (f.key() == "name") {
              d.name = f.value().get<std::string>();
            } else if (f.key() == "code") {
              d.code = f.value().get<std::string>();
            } else if (f.key() == "arity") {
              d.arity = f.value().get<int>();
            } else {
              return Error{fmt::format("domain file: unknown predicate key '{}'", f.key())};
            }
          }
          if (d.code.empty()) d.code = d.name;
          spec.predicates.push_back(d);
        }
      } else {
        return Error{fmt::format("domain file: unknown key '{}'", it.key())};
      }
    }
  } catch (const nlohmann::json::exception& e) {
    return Error{fmt::format("domain file: wrong field type ({})", e.what())};
  }
  return create(std::move(spec));
}

std::vector<ObjectId> Domain::entity_objects(EntityId e) const {
  if (!is_pair(e)) return {e};
  const int rest = e - num_objects();
  return {rest / num_objects(), rest % num_objects()};
}

std::string Domain::entity_name(EntityId e) const {
  std::string out;
  for (ObjectId o : entity_objects(e)) {
    if (!out.empty()) out += ", ";
    out += object(o).name;
  }
  return out;
}

std::optional<ObjectId> Domain::find_object(std::string_view name) const {
  for (size_t i = 0; i < spec_.objects.size(); ++i) {
    if (spec_.objects[i].name == name) return static_cast<ObjectId>(i);
  }
  return std::nullopt;
}

std::optional<PredicateId> Domain::find_predicate(std::string_view name) const {
  for (size_t i = 0; i < spec_.predicates.size(); ++i) {
    if (spec_.predicates[i].name == name) return static_cast<PredicateId>(i);
  }
  for (size_t i = 0; i < spec_.predicates.size(); ++i) {
    if (spec_.predicates[i].code == name) return static_cast<PredicateId>(i);
  }
  return std::nullopt;
}

std::optional<TypeId> Domain::find_type(std::string_view name) const {
  for (size_t i = 0; i < spec_.types.size(); ++i) {
    if (spec_.types[i] == name) return static_cast<TypeId>(i);
  }
  return std::nullopt;
}

std::string Domain::object_names() const {
  return join_names(spec_.objects, [](const ObjectDef& o) { return o.name; });
}

std::string Domain::predicate_names() const {
  return join_names(spec_.predicates, [](const PredicateDef& p) { return p.name; });
}

}  // namespace rpn::symbolic
