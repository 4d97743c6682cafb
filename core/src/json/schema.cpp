// JSON Schema validation (the subset documented in aura/json/schema.hpp): the public
// Schema type over the compiled tree. compile() is schema_compile.cpp, validate() is
// schema_validate.cpp, the shared helpers are schema_text.cpp.
#include "aura/json/schema.hpp"

#include "schema_tree.hpp"

namespace aura::json {

struct Schema::Impl {
  detail::CompiledSchema compiled;
};

Schema::Schema(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Schema::Schema(Schema&&) noexcept = default;
Schema& Schema::operator=(Schema&&) noexcept = default;
Schema::~Schema() = default;

Schema Schema::compile(const nlohmann::json& schema) {
  auto impl = std::make_unique<Impl>();
  impl->compiled = detail::compile_schema(schema);
  return Schema(std::move(impl));
}

std::vector<SchemaError> Schema::validate(const nlohmann::json& instance) const {
  std::vector<SchemaError> errors;
  detail::validate_instance(*impl_->compiled.root, instance, errors);
  return errors;
}

}  // namespace aura::json
