#include "vantage/Files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "vantage/Error.h"

namespace fs = std::filesystem;

namespace vantage {

const char* temporaryPrefix() noexcept { return ".vantage-tmp-"; }

namespace {

[[noreturn]] void failWith(const fs::path& file, const std::string& doing, int error) {
  throw Error(ErrorKind::Runtime, "cannot write " + file.string() + ": " + doing + ": " + std::strerror(error) +
                                      (error == ENOSPC || error == EDQUOT ? " (the earlier file, if any, is unchanged)" : ""));
}

}  // namespace

void writeFileAtomically(const fs::path& file, std::string_view bytes) {
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::string pattern = (folder / (std::string(temporaryPrefix()) + file.filename().string() + ".XXXXXX")).string();
  // Names near NAME_MAX: shorten the temporary's copy of the name, not the target's.
  const std::size_t room = 255 - std::strlen(temporaryPrefix()) - 7;
  if (file.filename().string().size() > room)
    pattern = (folder / (std::string(temporaryPrefix()) + file.filename().string().substr(0, room) + ".XXXXXX")).string();
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) failWith(file, "cannot create a temporary file in " + folder.string(), errno);
  const std::string temporary(name.data());
  auto abandon = [&](const std::string& doing, int error) {
    ::close(fd);
    ::unlink(temporary.c_str());
    failWith(file, doing, error);
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      abandon("writing failed", errno);
    }
    done += static_cast<std::size_t>(n);
  }
  // mkstemp makes 0600; outputs are ordinary readable files.
  if (::fchmod(fd, 0644) != 0) abandon("setting its mode failed", errno);
  if (::fsync(fd) != 0) abandon("flushing to disk failed", errno);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    failWith(file, "closing failed", error);
  }
  // rename() replaces a symlink named `file` itself: its target is never written.
  if (::rename(temporary.c_str(), file.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    failWith(file, "renaming the temporary into place failed", error);
  }
  const int dfd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // the rename itself durable; a folder that cannot be synced is not an error
    ::close(dfd);
  }
}

}  // namespace vantage
