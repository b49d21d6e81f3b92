#include "core/error.h"

namespace sagitta::internal {

void ThrowCheckFailure(const char* expr, const char* file, int line,
                       const std::string& message) {
  std::string what = Cat("internal check failed: ", expr, " at ", file, ":", line);
  if (!message.empty()) what += " (" + message + ")";
  throw std::logic_error(what);
}

}  // namespace sagitta::internal
