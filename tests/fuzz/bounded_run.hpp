#pragma once
// Runs a fuzz loop in a child process whose address space is capped, so that an input that makes a
// parser allocate without bound fails (bad_alloc escapes, the child reports it) instead of
// swapping the machine, and a crash is reported instead of killing the test program. Under
// AddressSanitizer the cap is left off (ASan reserves terabytes of shadow memory) and ASan's own
// allocator checks apply.
#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define MM_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MM_UNDER_ASAN 1
#endif
#endif

namespace mm::test::fuzz {

// "" when `loop` returned normally in the child, else what went wrong.
inline std::string run_bounded(const std::function<void()>& loop, std::size_t address_space_bytes) {
  std::fflush(nullptr);
  const pid_t child = ::fork();
  if (child < 0) return "fork failed";
  if (child == 0) {
#ifndef MM_UNDER_ASAN
    const rlimit cap{address_space_bytes, address_space_bytes};
    ::setrlimit(RLIMIT_AS, &cap);
#else
    (void)address_space_bytes;
#endif
    try {
      loop();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fuzz: an exception escaped: %s\n", e.what());
      std::fflush(stderr);
      ::_exit(3);
    } catch (...) {
      ::_exit(4);
    }
    std::fflush(nullptr);
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  if (WIFSIGNALED(status)) return "the fuzz loop was killed by signal " + std::to_string(WTERMSIG(status));
  if (WEXITSTATUS(status) != 0) return "the fuzz loop exited with status " + std::to_string(WEXITSTATUS(status));
  return "";
}

}  // namespace mm::test::fuzz
