# The linker: LLVM's lld (Debian package lld) when the compiler can use it, else the default
# (GNU ld). Every test binary and `ehsteer` link the static libraries of all the modules below
# them; lld links them in about half the CPU time of GNU ld (ASan `ehsteer`: 0.9 vs 2.0 s).
# -DEHSTEER_LINKER=bfd (or gold, mold) picks another; -DEHSTEER_LINKER= keeps the compiler's.
include(CheckLinkerFlag)
set(EHSTEER_LINKER "lld" CACHE STRING "Linker for -fuse-ld= (lld, mold, gold, bfd; empty: the compiler's default)")
if(EHSTEER_LINKER)
  check_linker_flag(CXX "-fuse-ld=${EHSTEER_LINKER}" EHSTEER_HAVE_LINKER_${EHSTEER_LINKER})
  if(EHSTEER_HAVE_LINKER_${EHSTEER_LINKER})
    add_link_options(-fuse-ld=${EHSTEER_LINKER})
  else()
    message(STATUS "-fuse-ld=${EHSTEER_LINKER} does not link: using the compiler's default linker")
  endif()
endif()
