// The AddressSanitizer build's leak checker reads its options from here as well as from
// LSAN_OPTIONS: the suppressions of tests/lsan.supp (Mesa's process-lifetime allocations)
// apply to these test programs without any environment. No effect without ASan.
extern "C" const char* __lsan_default_options() { return "suppressions=" MDF_LSAN_SUPPRESSIONS; }
