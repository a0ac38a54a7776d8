#include "tests/support/source_dir.h"

namespace teleloco::test {

const char* sourceDir() { return TELELOCO_SOURCE_DIR; }

}  // namespace teleloco::test
