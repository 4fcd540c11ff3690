// Messages to the user on stderr. Warnings are always printed (they say something about the
// result); info lines only when verbose.
#pragma once

#include <string>

namespace hcsl {

void log_warning(const std::string& message);
void log_info(const std::string& message);
void set_verbose(bool verbose);
bool is_verbose();
// Counts warnings issued so far (tests use it to check that an extreme case warned).
int warning_count();

}  // namespace hcsl
