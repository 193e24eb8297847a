// Byte writer and bounds-checked reader for the serialised FMU state. Values are stored in the
// host's native byte order (a state restores on the same platform, in any process).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "model.hpp"

namespace spinflight::fmu {

class Writer {
public:
    explicit Writer(std::vector<char>& out) : out_(out) {}
    template <class T>
    void put(T value) {
        static_assert(std::is_arithmetic_v<T>, "plain numbers only");
        const char* p = reinterpret_cast<const char*>(&value);
        out_.insert(out_.end(), p, p + sizeof(T));
    }
    template <class Vector>
    void put_vector(const Vector& v) {
        for (Eigen::Index i = 0; i < v.size(); ++i) put<double>(v[i]);
    }

private:
    std::vector<char>& out_;
};

class Reader {
public:
    Reader(const char* data, std::size_t size, std::size_t offset)
        : data_(data), size_(size), offset_(offset) {}
    template <class T>
    T get() {
        static_assert(std::is_arithmetic_v<T>, "plain numbers only");
        if (size_ < sizeof(T) || offset_ > size_ - sizeof(T))
            throw ModelError("the serialised FMU state is truncated");
        T value;
        std::memcpy(&value, data_ + offset_, sizeof(T));
        offset_ += sizeof(T);
        return value;
    }
    template <class Vector>
    void get_vector(Vector& v) {
        for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = get<double>();
    }
    std::size_t offset() const { return offset_; }

private:
    const char* data_;
    std::size_t size_;
    std::size_t offset_;
};

}  // namespace spinflight::fmu
