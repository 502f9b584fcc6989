// The crop folders of object-train and object-eval (object_crops.hpp).
#include "object_crops.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/observe/object_classifier.hpp"

namespace terramap::app {

namespace fs = std::filesystem;

namespace {

bool isCropImage(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

using FileId = std::pair<dev_t, ino_t>;

/// The (device, inode) of what `path` names, links followed; false when it cannot be stat()ed.
bool fileId(const std::string& path, FileId& id) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  id = {st.st_dev, st.st_ino};
  return true;
}

struct Owner {
  size_t klass = 0;   ///< index into the classes
  std::string path;   ///< how it was first reached
};

/// One walk over every class folder: what was reached from which class.
class CropWalk {
 public:
  explicit CropWalk(const std::vector<ClassFolder>& classes) : classes_(classes) {}

  std::vector<SourceFolder> walk(size_t k) {
    const ClassFolder& c = classes_[k];
    std::error_code ec;
    if (!fs::exists(c.dir, ec)) throw FileError(c.dir, "no such folder of crops");
    if (!fs::is_directory(c.dir, ec)) throw FileError(c.dir, "not a folder of crops");
    FileId root{};
    if (!fileId(c.dir, root)) throw FileError(c.dir, "cannot open the folder of crops");
    // The folders above the class folder: a link to one of them is a loop.
    above_.clear();
    const fs::path canon = fs::weakly_canonical(fs::absolute(c.dir), ec);
    for (fs::path p = canon.parent_path(); !p.empty(); p = p.parent_path()) {
      FileId id{};
      if (fileId(p.string(), id)) above_.insert(id);
      if (p == p.root_path()) break;
    }
    klass_ = k;
    by_.clear();
    chain_.clear();
    visit(c.dir, root);
    if (by_.empty()) throw FileError(c.dir, "no crop images (.png, .jpg, .jpeg) in the folder or below it");
    std::vector<SourceFolder> out;
    const std::string cls = objectClassName(c.cls);
    for (auto& [folder, files] : by_) {
      std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
        return io::naturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
      });
      const std::string rel = fs::path(folder).lexically_relative(fs::path(c.dir)).generic_string();
      out.push_back({cls + (rel.empty() || rel == "." ? "" : "/" + rel), std::move(files)});
    }
    return out;
  }

 private:
  std::string flagOf(size_t k) const { return "--" + classes_[k].flag; }

  void visit(const std::string& dir, const FileId& id) {
    throwIfInterrupted();
    if (const auto it = folders_.find(id); it != folders_.end()) {
      if (it->second.klass == klass_) return;  // a second way to a folder already walked: once
      throw FileError(dir, "is reached from both " + flagOf(it->second.klass) + " (as " + it->second.path + ") and " +
                               flagOf(klass_) + "; each class needs crop folders of its own");
    }
    folders_[id] = {klass_, dir};
    chain_.push_back(id);
    std::vector<std::pair<std::string, FileId>> subfolders;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      throwIfInterrupted();
      const std::string p = it->path().string();
      std::error_code ec2;
      const bool link = it->is_symlink(ec2);
      const fs::file_status st = fs::status(it->path(), ec2);
      if (st.type() == fs::file_type::directory) {
        FileId sub{};
        if (!fileId(p, sub)) throw FileError(p, "cannot open the folder");
        if (link && (above_.count(sub) || std::find(chain_.begin(), chain_.end(), sub) != chain_.end())) {
          std::error_code ec3;
          const std::string target = fs::read_symlink(it->path(), ec3).string();
          throw FileError(p, "links to " + (target.empty() ? std::string("a folder") : "'" + target + "'") +
                                 ", a folder holding it: a loop; remove the link");
        }
        subfolders.emplace_back(p, sub);
        continue;
      }
      if (!isCropImage(it->path())) continue;
      const std::string why = io::notRegularFileReason(p);
      if (!why.empty()) throw FileError(p, why);
      FileId fid{};
      if (!fileId(p, fid)) throw FileError(p, "cannot open");
      if (const auto f = files_.find(fid); f != files_.end()) {
        if (f->second.klass == klass_) continue;  // the same crop reached twice: counted once
        throw FileError(p, "is the same file as " + f->second.path + " (" + flagOf(f->second.klass) +
                               "); a crop belongs to one class");
      }
      files_[fid] = {klass_, p};
      by_[dir].push_back(p);
    }
    if (ec) throw FileError(dir, "cannot list the folder: " + ec.message());
    for (const auto& [sub, sid] : subfolders) visit(sub, sid);
    chain_.pop_back();
  }

  const std::vector<ClassFolder>& classes_;
  std::map<FileId, Owner> folders_, files_;
  std::set<FileId> above_;
  std::vector<FileId> chain_;  ///< the folders from the class folder down to the one being walked
  size_t klass_ = 0;
  std::map<std::string, std::vector<std::string>> by_;
};

}  // namespace

std::vector<std::vector<SourceFolder>> listClassCrops(const std::vector<ClassFolder>& classes) {
  CropWalk w(classes);
  std::vector<std::vector<SourceFolder>> out;
  for (size_t k = 0; k < classes.size(); ++k) out.push_back(w.walk(k));
  return out;
}

cv::Mat readCrop(const std::string& path) {
  const io::ImageSize s = io::readImageSize(path);
  if (s.pixels() > kMaxCropPixels) {
    char b[96];
    std::snprintf(b, sizeof b, " (%.1f Mpx), more than the crop limit of %.0f Mpx", double(s.pixels()) / 1e6,
                  double(kMaxCropPixels) / 1e6);
    throw FileError(path, "crop is " + io::sizeText(s) + b);
  }
  if (s.width < kMinCropSide || s.height < kMinCropSide)
    throw FileError(path, "crop is " + io::sizeText(s) + ", smaller than the minimum of " + std::to_string(kMinCropSide) +
                              " pixels a side");
  io::ImageReadOptions opt;
  opt.max_pixels = kMaxCropPixels;
  return io::readColorImage(path, opt);
}

}  // namespace terramap::app
