// The ABI boundary of host->model_chat: the model area's ChatStatus becomes an aura_status
// here and nowhere else.
#include <catch2/catch.hpp>

#include "aura/plugin/host_services.hpp"

using aura::model::ChatStatus;
using aura::plugin::to_aura_status;

TEST_CASE("a model call's outcome maps to the ABI status a plugin reads") {
  CHECK(to_aura_status(ChatStatus::ok) == AURA_OK);
  CHECK(to_aura_status(ChatStatus::invalid_request) == AURA_INVALID_ARGUMENT);
  CHECK(to_aura_status(ChatStatus::not_configured) == AURA_NOT_SUPPORTED);
  CHECK(to_aura_status(ChatStatus::replay_miss) == AURA_NOT_FOUND);
  CHECK(to_aura_status(ChatStatus::cancelled) == AURA_STOPPED);
  CHECK(to_aura_status(ChatStatus::failed) == AURA_ERROR);
}

TEST_CASE("every model error kind ends a model call with a status a plugin can act on") {
  using aura::model::ErrorKind;
  CHECK(to_aura_status(aura::model::chat_status_for(ErrorKind::replay_miss)) == AURA_NOT_FOUND);
  CHECK(to_aura_status(aura::model::chat_status_for(ErrorKind::cancelled)) == AURA_STOPPED);
  for (ErrorKind kind : {ErrorKind::transport, ErrorKind::timeout, ErrorKind::http_status, ErrorKind::bad_response,
                         ErrorKind::cache_io, ErrorKind::unreachable})
    CHECK(to_aura_status(aura::model::chat_status_for(kind)) == AURA_ERROR);
}
