// The page `triax live --serve` serves: the cloud of directions filling, the coverage map,
// the fit's figures, what is still lacking and the next direction to cover, each redrawn
// from the server-sent events of /events (see live_state_json).
#pragma once

#include <string>

namespace triax::cli {

const std::string& live_page();

}  // namespace triax::cli
