// ces::error — the one exception type the runtime throws for bad input: invalid distribution
// parameters, malformed enumerations, impossible Bayes updates, bad configuration. The message
// always says what was wrong and with which value, so a robot log is enough to find the cause.
#pragma once

#include <stdexcept>
#include <string>

namespace ces {

class error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace ces
