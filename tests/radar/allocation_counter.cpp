#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

#ifndef __SANITIZE_ADDRESS__
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#endif

namespace radcal::radar {

bool AllocationCountingAvailable() {
#ifdef __SANITIZE_ADDRESS__
  return false;
#else
  return true;
#endif
}

long AllocationCount() {
  return g_allocations.load();
}

}  // namespace radcal::radar
