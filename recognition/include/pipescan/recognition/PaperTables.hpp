#pragma once

// The figures of Himri, Ridao and Gracias (2021) that pipescan's reports stand beside, as the
// paper prints them: Table 3's 'SYN' rows (confusion on synthetic views, percent) and Tables 5
// and 6 (average recognition on the real mission, percent; accuracy, recall and precision per
// class). The paper gives no R-Socket (class 4) row in any of them.

#include <array>

#include "pipescan/recognition/database/Descriptors.hpp"

namespace pipescan::recognition::paper {

/// Table 3, one 'SYN' row: the share of views of class `true_class` given each class 1..6.
struct SynRow {
  DescriptorType descriptor;
  int true_class;
  std::array<double, 6> percent;
};

inline constexpr SynRow kTable3Syn[] = {
    {DescriptorType::kCvfh, 1, {63, 10, 7, 1, 2, 19}},
    {DescriptorType::kCvfh, 2, {2, 75, 7, 14, 1, 1}},
    {DescriptorType::kCvfh, 3, {4, 27, 65, 2, 1, 1}},
    {DescriptorType::kCvfh, 5, {17, 5, 1, 1, 54, 21}},
    {DescriptorType::kCvfh, 6, {9, 3, 1, 1, 1, 84}},
    {DescriptorType::kOurCvfh, 1, {62, 8, 11, 1, 2, 16}},
    {DescriptorType::kOurCvfh, 2, {2, 68, 11, 17, 1, 1}},
    {DescriptorType::kOurCvfh, 3, {2, 22, 71, 3, 1, 1}},
    {DescriptorType::kOurCvfh, 5, {13, 7, 4, 1, 63, 13}},
    {DescriptorType::kOurCvfh, 6, {10, 3, 4, 1, 1, 81}},
};

/// Tables 5 and 6 for one descriptor and method (0 descriptor alone, 1 Bayesian, 2 semantic).
struct ResultRow {
  DescriptorType descriptor;
  int method;
  double average_percent;  ///< Table 5
  /// Table 6: accuracy, recall, precision of classes 1, 2, 3, 5 and 6, then their average.
  std::array<std::array<double, 3>, 5> per_class;
  std::array<double, 3> average;
};

inline constexpr int kTable6Classes[] = {1, 2, 3, 5, 6};

inline constexpr ResultRow kTables5And6[] = {
    {DescriptorType::kCvfh,
     0,
     51.2,
     {{{0.65, 0.73, 0.60},
       {0.88, 0.87, 0.43},
       {0.70, 0.42, 0.95},
       {0.80, 0.25, 0.59},
       {0.73, 0.29, 0.05}}},
     {0.75, 0.51, 0.52}},
    {DescriptorType::kCvfh,
     1,
     68.6,
     {{{0.92, 1.00, 0.85},
       {0.99, 0.90, 1.00},
       {0.83, 0.57, 1.00},
       {0.96, 0.96, 0.84},
       {0.84, 0.00, 0.00}}},
     {0.91, 0.69, 0.74}},
    {DescriptorType::kCvfh,
     2,
     90.0,
     {{{0.99, 1.00, 0.98},
       {1.00, 0.97, 1.00},
       {0.83, 0.57, 1.00},
       {0.99, 0.96, 0.96},
       {0.84, 1.00, 0.17}}},
     {0.93, 0.90, 0.82}},
    {DescriptorType::kOurCvfh,
     0,
     50.8,
     {{{0.64, 0.49, 0.70},
       {0.67, 0.87, 0.18},
       {0.68, 0.41, 0.98},
       {0.88, 0.59, 0.90},
       {0.70, 0.18, 0.03}}},
     {0.71, 0.50, 0.56}},
    {DescriptorType::kOurCvfh,
     1,
     59.8,
     {{{0.78, 0.60, 0.92},
       {0.75, 0.93, 0.22},
       {0.75, 0.47, 1.00},
       {0.96, 0.99, 0.87},
       {0.76, 0.00, 0.00}}},
     {0.80, 0.60, 0.60}},
    {DescriptorType::kOurCvfh,
     2,
     85.0,
     {{{0.92, 0.84, 0.99},
       {0.93, 0.97, 0.49},
       {0.82, 0.57, 0.97},
       {1.00, 0.99, 1.00},
       {0.82, 0.88, 0.15}}},
     {0.90, 0.85, 0.72}},
};

}  // namespace pipescan::recognition::paper
