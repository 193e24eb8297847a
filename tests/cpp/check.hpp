// A minimal test harness: each test file is one executable registered with ctest.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace spinflight_test {

struct Case {
    const char* name;
    std::function<void()> body;
};

inline std::vector<Case>& cases() {
    static std::vector<Case> all;
    return all;
}
inline int& failures() {
    static int n = 0;
    return n;
}

struct Register {
    Register(const char* name, std::function<void()> body) { cases().push_back({name, body}); }
};

inline void report(bool ok, const char* file, int line, const std::string& what) {
    if (!ok) {
        ++failures();
        std::printf("  FAILED %s:%d: %s\n", file, line, what.c_str());
    }
}

inline int run_all() {
    for (const auto& c : cases()) {
        const int before = failures();
        c.body();
        std::printf("%s %s\n", failures() == before ? "ok  " : "FAIL", c.name);
    }
    std::printf("%zu cases, %d failed checks\n", cases().size(), failures());
    return failures() == 0 ? 0 : 1;
}

}  // namespace spinflight_test

#define SF_CAT2(a, b) a##b
#define SF_CAT(a, b) SF_CAT2(a, b)
#define TEST_CASE(name)                                                              \
    static void SF_CAT(test_fn_, __LINE__)();                                        \
    static spinflight_test::Register SF_CAT(test_reg_, __LINE__)(name, SF_CAT(test_fn_, __LINE__)); \
    static void SF_CAT(test_fn_, __LINE__)()

#define CHECK(cond) spinflight_test::report((cond), __FILE__, __LINE__, #cond)
#define CHECK_CLOSE(a, b, tol)                                                           \
    do {                                                                                 \
        const double sf_a = (a), sf_b = (b), sf_t = (tol);                               \
        char sf_buf[256];                                                                \
        std::snprintf(sf_buf, sizeof sf_buf, "%s = %.17g vs %s = %.17g (|diff| %.3g > %.3g)", \
                      #a, sf_a, #b, sf_b, std::abs(sf_a - sf_b), sf_t);                  \
        spinflight_test::report(std::abs(sf_a - sf_b) <= sf_t, __FILE__, __LINE__, sf_buf); \
    } while (0)
#define CHECK_THROWS(expr)                                                               \
    do {                                                                                 \
        bool sf_threw = false;                                                           \
        try { (void)(expr); } catch (const std::exception&) { sf_threw = true; }         \
        spinflight_test::report(sf_threw, __FILE__, __LINE__, "expected an exception: " #expr); \
    } while (0)

#define TEST_MAIN() \
    int main() { return spinflight_test::run_all(); }
