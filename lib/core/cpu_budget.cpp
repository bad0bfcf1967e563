#include "core/cpu_budget.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace smartway::core {

CpuBudget::CpuBudget(int cores) : cores_(cores), free_(cores) {
  if (cores < 1 || cores > 1024)
    throw std::invalid_argument("CpuBudget: cores must be in [1, 1024], got " +
                                std::to_string(cores));
}

bool CpuBudget::isNext(uint64_t ticket) const {
  const auto first =
      std::min_element(waiting_.begin(), waiting_.end(), [](const Request& a, const Request& b) {
        return a.priority != b.priority ? a.priority > b.priority : a.ticket < b.ticket;
      });
  return first != waiting_.end() && first->ticket == ticket;
}

CpuBudget::Lease CpuBudget::acquire(int cores, int priority) {
  const int n = std::clamp(cores, 1, cores_);
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t ticket = next_ticket_++;
  waiting_.push_back({priority, ticket});
  changed_.wait(lock, [&] { return isNext(ticket) && free_ >= n; });
  free_ -= n;
  waiting_.erase(std::find_if(waiting_.begin(), waiting_.end(),
                              [&](const Request& r) { return r.ticket == ticket; }));
  lock.unlock();
  changed_.notify_all();  // the next request may fit in what is left
  return Lease(this, n);
}

CpuBudget::Lease CpuBudget::acquireFrom(CpuBudget* budget, int cores, int priority) {
  return budget ? budget->acquire(cores, priority) : Lease();
}

int CpuBudget::freeCores() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return free_;
}

int CpuBudget::waiting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(waiting_.size());
}

void CpuBudget::release(int cores) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    free_ += cores;
  }
  changed_.notify_all();
}

CpuBudget::Lease::Lease(Lease&& other) noexcept : budget_(other.budget_), cores_(other.cores_) {
  other.budget_ = nullptr;
  other.cores_ = 0;
}

CpuBudget::Lease& CpuBudget::Lease::operator=(Lease&& other) noexcept {
  if (this != &other) {
    release();
    budget_ = other.budget_;
    cores_ = other.cores_;
    other.budget_ = nullptr;
    other.cores_ = 0;
  }
  return *this;
}

CpuBudget::Lease::~Lease() { release(); }

void CpuBudget::Lease::release() {
  if (budget_) budget_->release(cores_);
  budget_ = nullptr;
  cores_ = 0;
}

}  // namespace smartway::core
