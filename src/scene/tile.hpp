#pragma once
// A wider bed made of side-by-side copies of a settled one: the box is
// periodic in x, so k copies placed at x + c W form a settled bed of width
// k W in which every copy carries its own intruder. The physics per grain is
// the reference system's, which is what a benchmark of cost against size
// needs, without pouring and settling a large bed from scratch.
#include "io/checkpoint.hpp"

namespace dragdem::scene {

// Copy c of disk `id` gets id c * n + id (n disks per copy). Contact
// histories are copied with their pairs, a pair that wrapped around the
// boundary of the original box joining neighbouring copies. Throws Error
// for copies < 1 or a checkpoint in the middle of a drag (a moving intruder).
io::Checkpoint tile_x(const io::Checkpoint& bed, int copies);

}  // namespace dragdem::scene
