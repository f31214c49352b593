#include "fruitmesh/grade/maturity.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <random>
#include <set>
#include <string>
#include <utility>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"

namespace fruitmesh {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr const char* kModelFormat = "fruitmesh-maturity-model";

/// Every classifier's name, in the order an unknown name's error lists them.
constexpr std::pair<MaturityClassifier, const char*> kClassifierNames[] = {
    {MaturityClassifier::kSvm, "svm"},
    {MaturityClassifier::kRandomForest, "rf"},
    {MaturityClassifier::kKnn, "knn"},
};

/// Random forest: enough trees that the vote shares settle; depth and leaf size left loose, as
/// a forest overfits little (Breiman 2001).
constexpr int kForestTrees = 200;
constexpr int kForestMaxDepth = 25;
constexpr int kForestMinLeaf = 2;
/// k nearest neighbours: an odd k, small for a few hundred samples.
constexpr int kNeighbours = 5;
/// SVM: RBF kernel with gamma = 1 / features on standardised inputs (each feature of unit
/// variance, so the squared distance of two samples is about 2 x features) and C = 10, a soft
/// margin that tolerates a few mislabelled views.
constexpr double kSvmC = 10.0;

void append_hsi(std::vector<double>& out, const Hsi& hsi) {
  out.push_back(std::cos(hsi.h_deg * kRadPerDeg));
  out.push_back(std::sin(hsi.h_deg * kRadPerDeg));
  out.push_back(hsi.s);
  out.push_back(hsi.i);
}

cv::Mat standardised(const MaturityModel& model, const std::vector<std::vector<double>>& rows) {
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(model.mean.size()), CV_32F);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != model.mean.size()) {
      throw Error("maturity features: " + std::to_string(rows[r].size()) +
                  " values, the model has " + std::to_string(model.mean.size()));
    }
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      m.at<float>(static_cast<int>(r), static_cast<int>(c)) =
          static_cast<float>((rows[r][c] - model.mean[c]) / model.scale[c]);
    }
  }
  return m;
}

std::string serialise(const cv::Ptr<cv::ml::StatModel>& stat) {
  cv::FileStorage storage(".json", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  storage << "model"
          << "{";
  stat->write(storage);
  storage << "}";
  return storage.releaseAndGetString();
}

template <class T>
cv::Ptr<T> deserialise(const std::string& text) {
  try {
    cv::Ptr<T> stat = cv::Algorithm::loadFromString<T>(text);
    if (stat && stat->isTrained()) return stat;
  } catch (const cv::Exception&) {
  }
  throw Error("maturity model holds no readable classifier");
}

/// One SVM per label against the rest; its margin's sign is fixed so that positive means the
/// label (OpenCV's raw output has the sign of whichever response it met first).
cv::Ptr<cv::ml::SVM> train_one_against_rest(const cv::Mat& x, const std::vector<int>& y,
                                            int label) {
  cv::Mat responses(x.rows, 1, CV_32S);
  for (int r = 0; r < x.rows; ++r)
    responses.at<int>(r) = y[static_cast<std::size_t>(r)] == label ? 1 : -1;
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::RBF);
  svm->setC(kSvmC);
  svm->setGamma(1.0 / x.cols);
  svm->setTermCriteria(
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 10000, 1e-6));
  svm->train(x, cv::ml::ROW_SAMPLE, responses);
  return svm;
}

/// The sign that makes a positive raw margin mean the label: the mean raw output over the
/// label's own training rows.
double margin_sign(const cv::Ptr<cv::ml::SVM>& svm, const cv::Mat& x, const std::vector<int>& y,
                   int label) {
  cv::Mat raw;
  svm->predict(x, raw, cv::ml::StatModel::RAW_OUTPUT);
  double own = 0;
  for (int r = 0; r < x.rows; ++r) {
    if (y[static_cast<std::size_t>(r)] == label) own += raw.at<float>(r);
  }
  return own >= 0 ? 1.0 : -1.0;
}

std::vector<double> softmax(const std::vector<double>& scores) {
  const double top = *std::max_element(scores.begin(), scores.end());
  std::vector<double> p(scores.size());
  double sum = 0;
  for (std::size_t k = 0; k < scores.size(); ++k) sum += p[k] = std::exp(scores[k] - top);
  for (double& v : p) v /= sum;
  return p;
}

}  // namespace

FruitGrade grade_fruit(const ColorImage& image, Silhouette silhouette, int threshold,
                       std::optional<ShapeFeatures> shape, std::optional<double> mm_per_px,
                       const FrequencyParams& frequency) {
  FruitGrade g;
  g.image = image_features(silhouette);
  g.colour = fruit_colour(image, silhouette);
  g.frequency = frequency_features(image, silhouette, g.image, frequency);
  g.silhouette = std::move(silhouette);
  g.threshold = threshold;
  g.shape = std::move(shape);
  g.mm_per_px = mm_per_px;
  return g;
}

std::vector<double> maturity_features(const FruitGrade& grade, bool with_size) {
  std::vector<double> x;
  for (const ColourStats* stats : {&grade.colour.geometric, &grade.colour.standard}) {
    append_hsi(x, stats->mean);
    append_hsi(x, stats->median);
  }
  x.insert(x.end(), grade.colour.geometric.hue_histogram.begin(),
           grade.colour.geometric.hue_histogram.end());
  x.push_back(grade.image.roundness);
  x.push_back(grade.image.width_px / grade.image.length_px);
  x.insert(x.end(), grade.frequency.begin(), grade.frequency.end());
  if (with_size) {
    if (!grade.mm_per_px) {
      throw Error("the maturity model was trained with the fruit's size: give depth or a scale");
    }
    x.push_back(grade.image.length_px * *grade.mm_per_px);
    x.push_back(grade.image.width_px * *grade.mm_per_px);
  }
  return x;
}

std::vector<std::string> maturity_feature_names(const FrequencyParams& frequency, bool with_size) {
  std::vector<std::string> names;
  for (const char* model : {"geometric", "standard"}) {
    for (const char* stat : {"mean", "median"}) {
      for (const char* part : {"hue_cos", "hue_sin", "s", "i"}) {
        names.push_back(std::string(model) + "_" + stat + "_" + part);
      }
    }
  }
  for (int b = 0; b < kHueBins; ++b)
    names.push_back("hue_hist_" + std::to_string(b * 360 / kHueBins));
  names.emplace_back("roundness");
  names.emplace_back("width_over_length");
  const int tiles = frequency.side / frequency.block;
  for (int t = 0; t < tiles * tiles; ++t) {
    for (int g = 0; g < frequency.groups; ++g) {
      names.push_back("ch_" + std::to_string(t) + "_" + std::to_string(g));
    }
  }
  if (with_size) {
    names.emplace_back("length_mm");
    names.emplace_back("width_mm");
  }
  return names;
}

MaturityClassifier maturity_classifier_from_name(const std::string& name) {
  for (const auto& [classifier, classifier_name] : kClassifierNames) {
    if (name == classifier_name) return classifier;
  }
  std::string names;
  for (const auto& entry : kClassifierNames) {
    names += (names.empty() ? "" : ", ") + std::string(entry.second);
  }
  throw Error("classifier '" + name + "' is not one of " + names);
}

const char* maturity_classifier_name(MaturityClassifier classifier) {
  for (const auto& [named, name] : kClassifierNames) {
    if (named == classifier) return name;
  }
  return "rf";
}

MaturityModel train_maturity(const std::vector<std::vector<double>>& features,
                             const std::vector<std::string>& labels, MaturityClassifier classifier,
                             std::uint64_t seed) {
  if (features.empty() || features.size() != labels.size()) {
    throw Error("maturity training needs one label per sample");
  }
  MaturityModel model;
  model.classifier = classifier;
  const std::set<std::string> distinct(labels.begin(), labels.end());
  model.labels.assign(distinct.begin(), distinct.end());
  if (model.labels.size() < 2) throw Error("maturity training needs at least two labels");
  const std::size_t n = features.size(), d = features.front().size();
  model.mean.assign(d, 0.0);
  model.scale.assign(d, 0.0);
  for (const auto& row : features) {
    if (row.size() != d) throw Error("maturity training: samples of different lengths");
    for (std::size_t c = 0; c < d; ++c) {
      if (!std::isfinite(row[c])) throw Error("maturity training: a feature is not finite");
      model.mean[c] += row[c] / static_cast<double>(n);
    }
  }
  for (const auto& row : features) {
    for (std::size_t c = 0; c < d; ++c) {
      model.scale[c] +=
          (row[c] - model.mean[c]) * (row[c] - model.mean[c]) / static_cast<double>(n);
    }
  }
  // A feature constant over the training set keeps scale 1: it carries nothing either way.
  for (double& s : model.scale) s = s > 0 ? std::sqrt(s) : 1.0;
  const cv::Mat x = standardised(model, features);
  std::vector<int> y(n);
  for (std::size_t r = 0; r < n; ++r) {
    y[r] = static_cast<int>(std::lower_bound(model.labels.begin(), model.labels.end(), labels[r]) -
                            model.labels.begin());
  }
  cv::setRNGSeed(static_cast<int>(seed % 2147483647u));
  switch (classifier) {
    case MaturityClassifier::kSvm:
      for (int label = 0; label < static_cast<int>(model.labels.size()); ++label) {
        const cv::Ptr<cv::ml::SVM> svm = train_one_against_rest(x, y, label);
        model.opencv.push_back(serialise(svm));
        model.margin_signs.push_back(margin_sign(svm, x, y, label));
      }
      break;
    case MaturityClassifier::kRandomForest: {
      cv::Mat responses(x.rows, 1, CV_32S);
      for (int r = 0; r < x.rows; ++r) responses.at<int>(r) = y[static_cast<std::size_t>(r)];
      cv::Ptr<cv::ml::RTrees> forest = cv::ml::RTrees::create();
      forest->setMaxDepth(kForestMaxDepth);
      forest->setMinSampleCount(kForestMinLeaf);
      forest->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, kForestTrees, 0));
      forest->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, responses));
      model.opencv.push_back(serialise(forest));
      break;
    }
    case MaturityClassifier::kKnn: {
      cv::Mat responses(x.rows, 1, CV_32F);
      for (int r = 0; r < x.rows; ++r)
        responses.at<float>(r) = static_cast<float>(y[static_cast<std::size_t>(r)]);
      cv::Ptr<cv::ml::KNearest> knn = cv::ml::KNearest::create();
      knn->setDefaultK(kNeighbours);
      knn->train(x, cv::ml::ROW_SAMPLE, responses);
      model.opencv.push_back(serialise(knn));
      break;
    }
  }
  return model;
}

namespace {

/// A model's OpenCV classifiers read back once, for predictions over many samples.
struct LoadedClassifier {
  std::vector<cv::Ptr<cv::ml::SVM>> svms;
  cv::Ptr<cv::ml::RTrees> forest;
  cv::Ptr<cv::ml::KNearest> knn;
};

LoadedClassifier load_classifier(const MaturityModel& model) {
  LoadedClassifier loaded;
  const std::size_t k = model.labels.size();
  switch (model.classifier) {
    case MaturityClassifier::kSvm:
      if (model.opencv.size() != k || model.margin_signs.size() != k) {
        throw Error("maturity model: one SVM per label expected");
      }
      for (const std::string& text : model.opencv)
        loaded.svms.push_back(deserialise<cv::ml::SVM>(text));
      break;
    case MaturityClassifier::kRandomForest:
      if (model.opencv.size() != 1) throw Error("maturity model: one forest expected");
      loaded.forest = deserialise<cv::ml::RTrees>(model.opencv.front());
      break;
    case MaturityClassifier::kKnn:
      if (model.opencv.size() != 1) throw Error("maturity model: one neighbour set expected");
      loaded.knn = deserialise<cv::ml::KNearest>(model.opencv.front());
      break;
  }
  return loaded;
}

MaturityPrediction predict_loaded(const MaturityModel& model, const LoadedClassifier& loaded,
                                  const std::vector<double>& x) {
  const cv::Mat sample = standardised(model, {x});
  const std::size_t k = model.labels.size();
  MaturityPrediction out;
  out.probabilities.assign(k, 0.0);
  switch (model.classifier) {
    case MaturityClassifier::kSvm: {
      std::vector<double> margins(k);
      for (std::size_t c = 0; c < k; ++c) {
        margins[c] = model.margin_signs[c] *
                     loaded.svms[c]->predict(sample, cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
      }
      out.probabilities = softmax(margins);
      break;
    }
    case MaturityClassifier::kRandomForest: {
      const auto& forest = loaded.forest;
      cv::Mat votes;
      forest->getVotes(sample, votes, 0);
      // Row 0 holds the class responses, row 1 this sample's votes for each.
      double total = 0;
      for (int c = 0; c < votes.cols; ++c) {
        const int label = votes.at<int>(0, c);
        if (label < 0 || label >= static_cast<int>(k)) continue;
        out.probabilities[static_cast<std::size_t>(label)] = votes.at<int>(1, c);
        total += votes.at<int>(1, c);
      }
      if (total > 0) {
        for (double& p : out.probabilities) p /= total;
      }
      break;
    }
    case MaturityClassifier::kKnn: {
      const auto& knn = loaded.knn;
      cv::Mat result, neighbours;
      knn->findNearest(sample, knn->getDefaultK(), result, neighbours);
      for (int c = 0; c < neighbours.cols; ++c) {
        const int label = static_cast<int>(std::lround(neighbours.at<float>(0, c)));
        if (label >= 0 && label < static_cast<int>(k)) {
          out.probabilities[static_cast<std::size_t>(label)] += 1.0 / neighbours.cols;
        }
      }
      break;
    }
  }
  const auto best = std::max_element(out.probabilities.begin(), out.probabilities.end());
  out.label = model.labels[static_cast<std::size_t>(best - out.probabilities.begin())];
  return out;
}

}  // namespace

MaturityPrediction predict_maturity(const MaturityModel& model, const std::vector<double>& x) {
  return predict_loaded(model, load_classifier(model), x);
}

CrossValidation cross_validate_maturity(const std::vector<std::vector<double>>& features,
                                        const std::vector<std::string>& labels,
                                        const std::vector<std::string>& groups,
                                        MaturityClassifier classifier, int folds,
                                        std::uint64_t seed) {
  if (features.size() != labels.size() || (!groups.empty() && groups.size() != labels.size())) {
    throw Error("cross-validation needs one label (and group) per sample");
  }
  if (folds < 2) throw Error("cross-validation needs at least 2 folds");
  // Each sample's group: its fruit, or itself when it has none.
  std::vector<std::string> group_of(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    group_of[i] = groups.empty() || groups[i].empty() ? "#" + std::to_string(i) : groups[i];
  }
  std::vector<std::string> distinct(group_of.begin(), group_of.end());
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (static_cast<int>(distinct.size()) < folds) {
    throw Error("cross-validation: " + std::to_string(distinct.size()) + " fruit for " +
                std::to_string(folds) + " folds");
  }
  std::mt19937_64 random(seed);
  std::shuffle(distinct.begin(), distinct.end(), random);
  std::map<std::string, int> fold_of;
  for (std::size_t g = 0; g < distinct.size(); ++g)
    fold_of[distinct[g]] = static_cast<int>(g) % folds;

  CrossValidation cv;
  cv.folds = folds;
  const std::set<std::string> all(labels.begin(), labels.end());
  cv.labels.assign(all.begin(), all.end());
  const std::size_t k = cv.labels.size();
  cv.confusion.assign(k, std::vector<int>(k, 0));
  const auto index_of = [&](const std::string& label) {
    return static_cast<std::size_t>(std::lower_bound(cv.labels.begin(), cv.labels.end(), label) -
                                    cv.labels.begin());
  };
  for (int f = 0; f < folds; ++f) {
    std::vector<std::vector<double>> train_x;
    std::vector<std::string> train_y;
    std::vector<std::size_t> test;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      if (fold_of[group_of[i]] == f) {
        test.push_back(i);
      } else {
        train_x.push_back(features[i]);
        train_y.push_back(labels[i]);
      }
    }
    const MaturityModel model =
        train_maturity(train_x, train_y, classifier, seed + static_cast<std::uint64_t>(f));
    const LoadedClassifier loaded = load_classifier(model);
    for (std::size_t i : test) {
      cv.confusion[index_of(labels[i])]
                  [index_of(predict_loaded(model, loaded, features[i]).label)] += 1;
    }
  }
  int right = 0, total = 0;
  for (std::size_t t = 0; t < k; ++t) {
    const int row = std::accumulate(cv.confusion[t].begin(), cv.confusion[t].end(), 0);
    cv.per_class_accuracy.push_back(row > 0 ? static_cast<double>(cv.confusion[t][t]) / row : 0.0);
    right += cv.confusion[t][t];
    total += row;
  }
  cv.overall_accuracy = total > 0 ? static_cast<double>(right) / total : 0.0;
  return cv;
}

void write_maturity_model(const std::filesystem::path& path, const MaturityModel& model) {
  nlohmann::ordered_json j;
  j["format"] = kModelFormat;
  j["classifier"] = maturity_classifier_name(model.classifier);
  j["labels"] = model.labels;
  j["with_size"] = model.with_size;
  j["frequency"] = {{"side", model.frequency.side},
                    {"block", model.frequency.block},
                    {"groups", model.frequency.groups}};
  j["feature_names"] = model.feature_names;
  j["mean"] = model.mean;
  j["scale"] = model.scale;
  j["margin_signs"] = model.margin_signs;
  j["opencv"] = model.opencv;
  write_file_atomically(path, j.dump(1) + "\n");
}

MaturityModel read_maturity_model(const std::filesystem::path& path) {
  const std::string where = path.string();
  nlohmann::json j;
  try {
    const MappedFile file(path);
    j = nlohmann::json::parse(file.bytes());
  } catch (const nlohmann::json::exception&) {
    throw Error(where + ": not JSON");
  }
  const auto format = j.is_object() ? j.find("format") : j.end();
  if (!j.is_object() || format == j.end() || !format->is_string() ||
      format->get<std::string>() != kModelFormat) {
    throw Error(where + ": not a fruitmesh maturity model (train one with train-maturity)");
  }
  MaturityModel m;
  try {
    m.classifier = maturity_classifier_from_name(j.at("classifier").get<std::string>());
    m.labels = j.at("labels").get<std::vector<std::string>>();
    m.with_size = j.at("with_size").get<bool>();
    m.frequency.side = j.at("frequency").at("side").get<int>();
    m.frequency.block = j.at("frequency").at("block").get<int>();
    m.frequency.groups = j.at("frequency").at("groups").get<int>();
    m.feature_names = j.at("feature_names").get<std::vector<std::string>>();
    m.mean = j.at("mean").get<std::vector<double>>();
    m.scale = j.at("scale").get<std::vector<double>>();
    m.margin_signs = j.at("margin_signs").get<std::vector<double>>();
    m.opencv = j.at("opencv").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": maturity model field missing or of the wrong type (" + e.what() + ")");
  }
  if (m.labels.size() < 2 || m.mean.size() != m.feature_names.size() ||
      m.scale.size() != m.mean.size() || m.opencv.empty()) {
    throw Error(where + ": maturity model is inconsistent (labels, features or classifier)");
  }
  for (double s : m.scale) {
    if (!(s > 0) || !std::isfinite(s)) throw Error(where + ": maturity model has a bad scale");
  }
  try {
    check_frequency_params(m.frequency);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  if (m.classifier == MaturityClassifier::kSvm &&
      (m.margin_signs.size() != m.labels.size() ||
       std::any_of(m.margin_signs.begin(), m.margin_signs.end(),
                   [](double s) { return s != 1.0 && s != -1.0; }))) {
    throw Error(where + ": maturity model's SVM needs one margin sign, +1 or -1, per label");
  }
  return m;
}

}  // namespace fruitmesh
