// SHA-256 against the FIPS 180-4 / NIST CSRC example vectors and padding boundaries.
#include "description/hash.hpp"

#include <catch2/catch.hpp>

#include <string>

using ars::gen::sha256_hex;

TEST_CASE("sha256 matches the FIPS 180-4 example vectors", "[hash]") {
  // One-block messages (FIPS 180-2 appendix B.1; the empty message).
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Two-block message (appendix B.2): 448 bits, the padding needs a second block.
  CHECK(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // Long message (appendix B.3): one million 'a'.
  CHECK(sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("sha256 pads correctly at every block boundary", "[hash]") {
  // 55 bytes is the longest message whose length still fits in its own block; 56..63 need a
  // second block; 64 and 120 cross full-block boundaries. Reference: coreutils sha256sum.
  struct Case {
    size_t length;
    const char* digest;
  };
  const Case cases[] = {
      {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
      {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
      {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
      {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
      {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
      {119, "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"},
      {120, "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c"},
  };
  for (const Case& c : cases) {
    INFO("message of " << c.length << " 'a'");
    CHECK(sha256_hex(std::string(c.length, 'a')) == c.digest);
  }
}

TEST_CASE("sha256 hashes bytes, including NUL and high bytes", "[hash]") {
  // A string_view with an embedded NUL must not be cut there; bytes >= 0x80 must not
  // sign-extend. Reference: Python's hashlib.
  CHECK(sha256_hex(std::string("a\0b", 3)) ==
        "59b271ae1bbcb1d31d41929817f4b16fb439eb4f31520b5ad1d5ce98920a7138");
  CHECK(sha256_hex(std::string("\xff\xfe\x00\x80", 4)) ==
        "5a741968f40e57485ed6e1a1af381adeb2714223c35acedf1ad0670e42df2eb5");
}
