// An object the binding lets several Python threads share: every method that reads or
// changes its state takes the object's mutex, and waits for it with the GIL released (a
// thread holding the GIL while it waits for the mutex, and the thread holding the mutex
// waiting for the GIL to return, would deadlock). Calls on one object from two threads are
// thereby serialised, in whatever order they arrive; separate objects never wait for each other.
#pragma once

#include <pybind11/pybind11.h>

#include <mutex>
#include <utility>

namespace brickfit::py_io {

template <class T>
struct Locked : T {
  using T::T;
  mutable std::mutex mutex;
};

// Runs f() holding `object`'s mutex, without the GIL.
template <class T, class F>
auto locked(const Locked<T>& object, F&& f) {
  pybind11::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(object.mutex);
  return std::forward<F>(f)();
}

}  // namespace brickfit::py_io
