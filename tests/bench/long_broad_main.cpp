// attitude_long_broad <source.mat> <out.mat> <seconds>: a BROAD trial tiled to last at least <seconds>
// (long_broad.hpp), for measuring memory on long recordings by hand (docs/streaming.md).
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "long_broad.hpp"

int main(int argc, char **argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s <source.mat> <out.mat> <seconds>\n", argv[0]);
    return 2;
  }
  try {
    const std::size_t k = attitude::bench::repeats_for(argv[1], std::atof(argv[3]));
    const std::size_t n = attitude::bench::write_long_broad(argv[1], argv[2], k);
    std::printf("%s: %zu samples (%zu repeats)\n", argv[2], n, k);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
