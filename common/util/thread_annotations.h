// Clang's thread-safety annotations (-Wthread-safety), empty under other
// compilers: which mutex guards a member, which functions need it held.
// The fuzz build (clang, deploy/fuzz.sh) compiles with
// -Werror=thread-safety, so a guarded member touched without its mutex
// fails the build. Use with util::Mutex (common/util/mutex.h); std::mutex is
// not annotated. docs/ARCHITECTURE.md, "Threads".
#ifndef DTD3_COMMON_UTIL_THREAD_ANNOTATIONS_H_
#define DTD3_COMMON_UTIL_THREAD_ANNOTATIONS_H_

#if defined(__clang__)
#define DTD3_THREAD_ANNOTATION(x) __attribute__((x))
#else
#define DTD3_THREAD_ANNOTATION(x)
#endif

// A type that is a mutex.
#define CAPABILITY(name) DTD3_THREAD_ANNOTATION(capability(name))
// A type that holds a mutex for its lifetime (a lock guard).
#define SCOPED_CAPABILITY DTD3_THREAD_ANNOTATION(scoped_lockable)
// A member read or written only with `mu` held.
#define GUARDED_BY(mu) DTD3_THREAD_ANNOTATION(guarded_by(mu))
// A pointer whose target is read or written only with `mu` held.
#define PT_GUARDED_BY(mu) DTD3_THREAD_ANNOTATION(pt_guarded_by(mu))
// A function the caller must call with the mutex(es) held.
#define REQUIRES(...) DTD3_THREAD_ANNOTATION(requires_capability(__VA_ARGS__))
// A function the caller must call without the mutex(es) held (it takes them).
#define EXCLUDES(...) DTD3_THREAD_ANNOTATION(locks_excluded(__VA_ARGS__))
#define ACQUIRE(...) DTD3_THREAD_ANNOTATION(acquire_capability(__VA_ARGS__))
#define RELEASE(...) DTD3_THREAD_ANNOTATION(release_capability(__VA_ARGS__))
#define TRY_ACQUIRE(...) DTD3_THREAD_ANNOTATION(try_acquire_capability(__VA_ARGS__))
// A function that checks at run time that the mutex is held (and aborts
// otherwise): after it, the analysis treats the mutex as held.
#define ASSERT_CAPABILITY(x) DTD3_THREAD_ANNOTATION(assert_capability(x))
#define RETURN_CAPABILITY(x) DTD3_THREAD_ANNOTATION(lock_returned(x))
// Opts one function out (say why beside it).
#define NO_THREAD_SAFETY_ANALYSIS DTD3_THREAD_ANNOTATION(no_thread_safety_analysis)

#endif  // DTD3_COMMON_UTIL_THREAD_ANNOTATIONS_H_
