// AllocationCount: how many times the global operator new of this test binary has run.
//
// allocation_counter.cpp replaces operator new and delete for the whole binary; keeping the
// replacement in its own translation unit stops the compiler from inlining it into callers.
// AddressSanitizer replaces the same operators with its own, so under ASan there is no counter
// (AllocationCountingAvailable() is false) and the allocation test is skipped there.
#pragma once

namespace radcal::radar {

bool AllocationCountingAvailable();
long AllocationCount();

}  // namespace radcal::radar
