#pragma once
/// @file unroll.h
/// TELELOCO_UNROLL before a loop over the arm's joints or a small matrix's rows: unroll it
/// completely. The bounds are compile-time, but GCC fully unrolls a nest (a triangular one
/// above all) only when told, and in these short loops the loop control otherwise costs about
/// as many instructions as the arithmetic (callgrind, bench_model).
#define TELELOCO_UNROLL _Pragma("GCC unroll 16")
