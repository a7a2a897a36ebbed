// Compiled by record_layout_probe.cmake: the host's record layout checks on
// the header it is given (the real one must pass; one with a field added to a
// block and its count left alone must fail to compile).
#include "objects/record_layout.hpp"

int main() { return 0; }
