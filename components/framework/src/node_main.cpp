// main() of a node executable; ASCENTO_DEFAULT_NODE is set per executable by
// ascento_node_executable() in CMake.
#include "ascento/framework/runtime.hpp"

int main(int argc, char** argv) { return ascento::fw::run_main(argc, argv, ASCENTO_DEFAULT_NODE); }
