#pragma once
// The vehicle's MAVLink signing key from a file: 64 hexadecimal digits (the
// 32 key bytes), surrounding white space allowed. The file must be a regular
// file that neither group nor others may read, write or execute (mode 0600
// or stricter): a key others can read signs commands for them.
#include <string>

#include "drivers/mavlink/mavlink_codec.hpp"

namespace firmware {

// Reads the key; false with `error` saying why ("PATH: readable by group or
// others (mode 0644): chmod 600 it").
bool read_signing_key_file(const std::string& path, drivers::mavlink::SigningKey& key, std::string& error);

}  // namespace firmware
