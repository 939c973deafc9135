// Temporary until the commands land (this commit only sets up the tree).
#include "dartcatch/tools/commands.hpp"
namespace dartcatch::tools {
int run_sim(Args) { return 1; }
}
