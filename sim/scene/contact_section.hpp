#pragma once
// The scene file's [contact] table -> ContactParams (keys: docs/scene-format.md).
#include "sim/contact/contact_params.hpp"
#include "sim/scene/toml_table.hpp"

namespace mm::sim {
ContactParams read_contact_section(const toml::value& table);
}
