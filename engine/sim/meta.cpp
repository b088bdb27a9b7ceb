#include "engine/sim/meta.hpp"

namespace skelarm {

const MetaValue* MetaValue::find(const std::string& key) const {
  if (!is_table()) return nullptr;
  for (const auto& [k, v] : table())
    if (k == key) return &v;
  return nullptr;
}

MetaValue* MetaValue::find(const std::string& key) {
  return const_cast<MetaValue*>(static_cast<const MetaValue&>(*this).find(key));
}

MetaValue& MetaValue::operator[](const std::string& key) {
  if (MetaValue* v = find(key)) return *v;
  table().emplace_back(key, MetaValue{});
  return table().back().second;
}

}  // namespace skelarm
