#include "plugin_file.hpp"

#include <elf.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

namespace galileo::detail {
namespace {

#if defined(__x86_64__)
constexpr Elf64_Half kMachine = EM_X86_64;
#elif defined(__aarch64__)
constexpr Elf64_Half kMachine = EM_AARCH64;
#else
#error "check_plugin_file: add this machine's ELF e_machine"
#endif
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the ELF reader assumes little-endian");

// Section tables and dynamic string tables of real plugins are kilobytes; a header claiming
// more is corrupt, and reading it would only allocate.
constexpr std::uint64_t kMaxTableBytes = 64u << 20;

class File {
 public:
  explicit File(const std::string& path) : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    struct stat st {};
    if (fd_ >= 0 && ::fstat(fd_, &st) == 0) {
      regular_ = S_ISREG(st.st_mode);
      size_ = static_cast<std::uint64_t>(st.st_size);
    }
  }
  ~File() {
    if (fd_ >= 0) ::close(fd_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  bool is_open() const { return fd_ >= 0; }
  bool regular() const { return regular_; }
  std::uint64_t size() const { return size_; }
  bool within(std::uint64_t offset, std::uint64_t n) const {
    return offset <= size_ && n <= size_ - offset;
  }
  // Reads n bytes at offset, only if they lie within the file.
  bool read(std::uint64_t offset, void* out, std::uint64_t n) const {
    return within(offset, n) &&
           ::pread(fd_, out, n, static_cast<off_t>(offset)) == static_cast<ssize_t>(n);
  }

 private:
  int fd_;
  bool regular_ = false;
  std::uint64_t size_ = 0;
};

std::string truncated(const char* what, std::uint64_t end, std::uint64_t size) {
  return std::string("is truncated: its ") + what + " ends at byte " + std::to_string(end) +
         ", the file has " + std::to_string(size) + " bytes";
}

bool exported(const Elf64_Sym& s) {
  const unsigned bind = ELF64_ST_BIND(s.st_info), vis = ELF64_ST_VISIBILITY(s.st_other);
  return s.st_shndx != SHN_UNDEF && s.st_shndx < SHN_LORESERVE &&
         (bind == STB_GLOBAL || bind == STB_WEAK) && (vis == STV_DEFAULT || vis == STV_PROTECTED);
}

}  // namespace

PluginFileCheck check_plugin_file(const std::string& path) {
  PluginFileCheck out;
  auto refuse = [&out](std::string why) {
    out.refusal = std::move(why);
    return out;
  };
  const File f(path);
  if (!f.is_open()) return refuse(std::string("cannot be opened: ") + std::strerror(errno));
  if (!f.regular()) return refuse("is not a regular file");
  Elf64_Ehdr eh{};
  if (!f.read(0, &eh, sizeof eh) || std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0)
    return refuse("is not a shared library (no ELF header)");
  if (eh.e_ident[EI_CLASS] != ELFCLASS64 || eh.e_ident[EI_DATA] != ELFDATA2LSB ||
      eh.e_machine != kMachine)
    return refuse("is a library for another machine (ELF class " +
                  std::to_string(eh.e_ident[EI_CLASS]) + ", machine " +
                  std::to_string(eh.e_machine) + "; this one is class " +
                  std::to_string(ELFCLASS64) + ", machine " + std::to_string(kMachine) + ")");
  if (eh.e_type != ET_DYN)
    return refuse("is not a shared library (ELF type " + std::to_string(eh.e_type) + ")");
  if (eh.e_phentsize != sizeof(Elf64_Phdr) ||
      (eh.e_shoff != 0 && eh.e_shentsize != sizeof(Elf64_Shdr)))
    return refuse("has a malformed ELF header");

  // Every loadable segment within the file: dlopen maps them whole, and touching a part
  // past the end of the file raises SIGBUS.
  const std::uint64_t ph_bytes = std::uint64_t{eh.e_phnum} * sizeof(Elf64_Phdr);
  std::vector<Elf64_Phdr> ph(eh.e_phnum);
  if (!f.read(eh.e_phoff, ph.data(), ph_bytes))
    return refuse(truncated("program header table", eh.e_phoff + ph_bytes, f.size()));
  for (const Elf64_Phdr& p : ph)
    if (p.p_type == PT_LOAD && !f.within(p.p_offset, p.p_filesz))
      return refuse(truncated("segment", p.p_offset + p.p_filesz, f.size()));
  if (eh.e_shoff == 0) return out;  // no section table: the symbols are left to dlopen

  const std::uint64_t sh_bytes = std::uint64_t{eh.e_shnum} * sizeof(Elf64_Shdr);
  if (sh_bytes > kMaxTableBytes) return refuse("has a malformed ELF header");
  std::vector<Elf64_Shdr> sh(eh.e_shnum);
  if (!f.read(eh.e_shoff, sh.data(), sh_bytes))
    return refuse(truncated("section table", eh.e_shoff + sh_bytes, f.size()));
  const Elf64_Shdr* dynsym = nullptr;
  for (const Elf64_Shdr& s : sh)
    if (s.sh_type == SHT_DYNSYM) dynsym = &s;
  if (dynsym == nullptr || dynsym->sh_link >= sh.size())
    return refuse("is not a Galileo plugin (it exports no symbols)");
  const Elf64_Shdr& strtab = sh[dynsym->sh_link];
  if (dynsym->sh_size > kMaxTableBytes || strtab.sh_size > kMaxTableBytes)
    return refuse("has a malformed symbol table");
  std::vector<Elf64_Sym> syms(dynsym->sh_size / sizeof(Elf64_Sym));
  std::vector<char> names(strtab.sh_size + 1, '\0');
  if (!f.read(dynsym->sh_offset, syms.data(), syms.size() * sizeof(Elf64_Sym)) ||
      !f.read(strtab.sh_offset, names.data(), strtab.sh_size))
    return refuse(truncated("symbol table", dynsym->sh_offset + dynsym->sh_size, f.size()));

  const Elf64_Sym *abi = nullptr, *reg = nullptr;
  for (const Elf64_Sym& s : syms) {
    if (s.st_name >= strtab.sh_size || !exported(s)) continue;
    const char* name = names.data() + s.st_name;
    if (std::strcmp(name, "galileo_plugin_abi_version") == 0) abi = &s;
    if (std::strcmp(name, "galileo_register_plugins") == 0) reg = &s;
  }
  if (abi == nullptr)
    return refuse("is not a Galileo plugin (no galileo_plugin_abi_version symbol)");
  if (reg == nullptr) return refuse("has no galileo_register_plugins function");
  // The version is a constant in a read-only section: its bytes are in the file.
  if (abi->st_shndx < sh.size() && abi->st_size == sizeof(int)) {
    const Elf64_Shdr& s = sh[abi->st_shndx];
    int version = 0;
    if (s.sh_type != SHT_NOBITS && s.sh_size >= sizeof(int) && abi->st_value >= s.sh_addr &&
        abi->st_value - s.sh_addr <= s.sh_size - sizeof(int) &&
        f.read(s.sh_offset + (abi->st_value - s.sh_addr), &version, sizeof version))
      out.abi_version = version;
  }
  return out;
}

}  // namespace galileo::detail
