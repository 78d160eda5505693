// Where the core hands work to a third-party library, so that a test's allocation counter
// (cpp/tests/test_allocations.cpp) can tell the core's own heap allocations from PCL's and
// OpenCV's. A thread-local tag, set for the duration of the call; costs two stores.
#pragma once

namespace brickfit::instrument {

enum class Library : int { brickfit = 0, pcl = 1, opencv = 2, eigen = 3 };

inline thread_local Library current_library = Library::brickfit;

// Tags the enclosing scope's allocations with `library` (nesting restores the outer tag).
class ThirdParty {
 public:
  explicit ThirdParty(Library library) : outer_(current_library) { current_library = library; }
  ~ThirdParty() { current_library = outer_; }
  ThirdParty(const ThirdParty&) = delete;
  ThirdParty& operator=(const ThirdParty&) = delete;

 private:
  Library outer_;
};

}  // namespace brickfit::instrument
