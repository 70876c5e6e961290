// Every Options struct with is_valid, over all components: the defaults are valid, and one field
// out of its documented range is refused with a reason naming the field (the typed test of
// onlinesurg/testing/options.hpp). One executable above every component, so one list.
#include <gtest/gtest.h>

#include "onlinesurg/camera/distortion.hpp"
#include "onlinesurg/camera/stereo_design.hpp"
#include "onlinesurg/control/cut_path_image.hpp"
#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/gaze.hpp"
#include "onlinesurg/control/gaze_simulation.hpp"
#include "onlinesurg/control/handeye.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/predictor.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/control/servo_simulation.hpp"
#include "onlinesurg/control/structure_extraction.hpp"
#include "onlinesurg/control/tremor_filter.hpp"
#include "onlinesurg/core/kalman.hpp"
#include "onlinesurg/experiment/simulated_pair.hpp"
#include "onlinesurg/gesture/codebook.hpp"
#include "onlinesurg/gesture/features.hpp"
#include "onlinesurg/gesture/gaussian_gestures.hpp"
#include "onlinesurg/gesture/gaussian_hmm.hpp"
#include "onlinesurg/gesture/hmm.hpp"
#include "onlinesurg/gesture/jigsaws.hpp"
#include "onlinesurg/gesture/kinematics.hpp"
#include "onlinesurg/gesture/network.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/gesture/spotting_study.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/gesture/trajectory.hpp"
#include "onlinesurg/pattern/checker.hpp"
#include "onlinesurg/pattern/codeword_index.hpp"
#include "onlinesurg/pattern/decoder.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/sim/decoding_experiment.hpp"
#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/renderer.hpp"
#include "onlinesurg/stereo/alpha_expansion.hpp"
#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/cost.hpp"
#include "onlinesurg/stereo/gcp.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/mrf.hpp"
#include "onlinesurg/stereo/pattern_gcps.hpp"
#include "onlinesurg/stereo/refinement.hpp"
#include "onlinesurg/testing/options.hpp"
#include "onlinesurg/tracking/ccd.hpp"
#include "onlinesurg/tracking/coherence.hpp"
#include "onlinesurg/tracking/reinit.hpp"
#include "onlinesurg/tracking/shaft_end.hpp"
#include "onlinesurg/tracking/synthetic.hpp"
#include "onlinesurg/tracking/tracker.hpp"

namespace onlinesurg::testing {

using camera::StereoDesignOptions;
using camera::UndistortOptions;
using control::CutPathOptions;
using control::CutSimulationOptions;
using control::GazeFilterOptions;
using control::GazeSimulationOptions;
using control::HandEyeOptions;
using control::HapticForceOptions;
using control::HapticGuideOptions;
using control::OperatorOptions;
using control::PathFollowingOptions;
using control::PredictorOptions;
using control::PSplineOptions;
using control::ServoOptions;
using control::ServoSimulationOptions;
using control::StructureExtractionOptions;
using control::TremorFilterOptions;
using experiment::SimulatedPairOptions;
using gesture::BaumWelchOptions;
using gesture::CodebookOptions;
using gesture::FeatureOptions;
using gesture::GaussianBaumWelchOptions;
using gesture::GaussianGestureOptions;
using gesture::JigsawsEvaluationOptions;
using gesture::JigsawsKinematicOptions;
using gesture::JigsawsOptions;
using gesture::KinematicFeatureOptions;
using gesture::RecognizerOptions;
using gesture::SpotterOptions;
using gesture::SpottingNetworkOptions;
using gesture::SpottingScoreOptions;
using gesture::SpottingStudyOptions;
using gesture::SynthOptions;
using pattern::CheckOptions;
using pattern::DecoderOptions;
using pattern::GeneratorOptions;
using pattern::MultiIndexHashOptions;
using sim::DecodingExperimentOptions;
using sim::LaparoscopeSequenceOptions;
using sim::ProceduralOptions;
using sim::RenderOptions;
using sim::SurfaceMarking;
using stereo::AlphaExpansionOptions;
using stereo::BeliefPropagationOptions;
using stereo::CostOptions;
using stereo::GcpOptions;
using stereo::PatternGcpOptions;
using stereo::RefinementOptions;
using stereo::SmoothnessOptions;
using stereo::StereoOptions;
using stereo::SubpixelOptions;
using tracking::CcdOptions;
using tracking::GlobalSearchOptions;
using tracking::HistogramOptions;
using tracking::MotionOptions;
using tracking::OctreeOptions;
using tracking::RansacLineOptions;
using tracking::ShaftEndOptions;
using tracking::SyntheticOptions;
using tracking::TrackerOptions;

// core
ONLINESURG_INVALID_FIELD(KalmanOptions, "process_noise", options.process_noise = -1.0);

// camera
ONLINESURG_INVALID_FIELD(UndistortOptions, "max_iterations", options.max_iterations = 0);
ONLINESURG_INVALID_FIELD(StereoDesignOptions, "focal_px", options.focal_px = 0.0);

// pattern
ONLINESURG_INVALID_FIELD(CheckOptions, "word_size", options.word_size = 0);
ONLINESURG_INVALID_FIELD(GeneratorOptions, "word_size", options.word_size = 0);
ONLINESURG_INVALID_FIELD(DecoderOptions, "alpha", options.alpha = 2.0);
ONLINESURG_INVALID_FIELD(MultiIndexHashOptions, "substrings", options.substrings = 65);

// sim
ONLINESURG_INVALID_FIELD(DecodingExperimentOptions, "distance_mm", options.distance_mm = -1.0);
ONLINESURG_INVALID_FIELD(ProceduralOptions, "distance_mm", options.distance_mm = 0.1);
ONLINESURG_INVALID_FIELD(RenderOptions, "samples_per_pixel", options.samples_per_pixel = 3);
ONLINESURG_INVALID_FIELD(LaparoscopeSequenceOptions, "width and height", options.width = 8);

// stereo
ONLINESURG_INVALID_FIELD(AlphaExpansionOptions, "max_cycles", options.max_cycles = 0);
ONLINESURG_INVALID_FIELD(BeliefPropagationOptions, "iterations", options.iterations = 0);
ONLINESURG_INVALID_FIELD(CostOptions, "num_disparities", options.num_disparities = 1);
ONLINESURG_INVALID_FIELD(GcpOptions, "lambda", options.lambda = -1.0);
ONLINESURG_INVALID_FIELD(SmoothnessOptions, "truncation", options.truncation = -1);
ONLINESURG_INVALID_FIELD(PatternGcpOptions, "max_row_offset", options.max_row_offset = -1.0);
ONLINESURG_INVALID_FIELD(RefinementOptions, "lr_tolerance", options.lr_tolerance = -1.0);
ONLINESURG_INVALID_FIELD(SubpixelOptions, "window_radius", options.window_radius = 6);
ONLINESURG_INVALID_FIELD(StereoOptions, "bp: iterations", options.bp.iterations = 0);

// tracking
ONLINESURG_INVALID_FIELD(CcdOptions, "points_per_edge", options.points_per_edge = 1);
ONLINESURG_INVALID_FIELD(HistogramOptions, "hue_bins", options.hue_bins = 0);
ONLINESURG_INVALID_FIELD(OctreeOptions, "depth", options.depth = 0);
ONLINESURG_INVALID_FIELD(GlobalSearchOptions, "downsample", options.downsample = 0);
ONLINESURG_INVALID_FIELD(RansacLineOptions, "max_iterations", options.max_iterations = 0);
ONLINESURG_INVALID_FIELD(ShaftEndOptions, "rays", options.rays = 1);
ONLINESURG_INVALID_FIELD(SyntheticOptions, "frames", options.frames = 0);
ONLINESURG_INVALID_FIELD(MotionOptions, "sigma", options.sigma_theta_rad = 0.0);
ONLINESURG_INVALID_FIELD(TrackerOptions, "ccd: points_per_edge", options.ccd.points_per_edge = 1);

// gesture
ONLINESURG_INVALID_FIELD(CodebookOptions, "size", options.size = 0);
ONLINESURG_INVALID_FIELD(FeatureOptions, "spacing_mm", options.spacing_mm = 0.0);
ONLINESURG_INVALID_FIELD(BaumWelchOptions, "max_iterations", options.max_iterations = 0);
ONLINESURG_INVALID_FIELD(RecognizerOptions, "states", options.states = 0);
ONLINESURG_INVALID_FIELD(JigsawsEvaluationOptions, "states", options.recognizer.states = 0);
ONLINESURG_INVALID_FIELD(SynthOptions, "rate_hz", options.rate_hz = 0.0);
ONLINESURG_INVALID_FIELD(JigsawsOptions, "rate_hz", options.rate_hz = 0.0);
ONLINESURG_INVALID_FIELD(GaussianGestureOptions, "states", options.states = 0);
ONLINESURG_INVALID_FIELD(SpottingNetworkOptions, "null_states", options.null_states = 0);
ONLINESURG_INVALID_FIELD(GaussianBaumWelchOptions, "max_iterations", options.max_iterations = 0);
ONLINESURG_INVALID_FIELD(JigsawsKinematicOptions, "decimation_candidates",
                         options.decimation_candidates = {0});
ONLINESURG_INVALID_FIELD(KinematicFeatureOptions, "slave or master", options.slave = false;
                         options.master = false);
ONLINESURG_INVALID_FIELD(SpotterOptions, "frame_s", options.frame_s = 0.0);
ONLINESURG_INVALID_FIELD(SpottingScoreOptions, "decimation", options.decimation = 0);
ONLINESURG_INVALID_FIELD(SpottingStudyOptions, "training_users", options.training_users = 0);

// control
ONLINESURG_INVALID_FIELD(PSplineOptions, "segments", options.segments = 0);
ONLINESURG_INVALID_FIELD(CutPathOptions, "min_skeleton_points", options.min_skeleton_points = 3);
ONLINESURG_INVALID_FIELD(StructureExtractionOptions, "threshold", options.threshold = 1.0);
ONLINESURG_INVALID_FIELD(SurfaceMarking, "width_mm", options.width_mm = 0.0);
ONLINESURG_INVALID_FIELD(OperatorOptions, "forward_speed", options.forward_speed = 0.0);
ONLINESURG_INVALID_FIELD(CutSimulationOptions, "human: forward_speed",
                         options.human.forward_speed = 0.0);
ONLINESURG_INVALID_FIELD(GazeFilterOptions, "tau", options.tau = 0.0);
ONLINESURG_INVALID_FIELD(GazeSimulationOptions, "sample_rate_hz", options.sample_rate_hz = 0.0);
ONLINESURG_INVALID_FIELD(HandEyeOptions, "target_size", options.target_size = 0.0);
ONLINESURG_INVALID_FIELD(PathFollowingOptions, "k1", options.k1 = 0.0);
ONLINESURG_INVALID_FIELD(HapticForceOptions, "damping_speed", options.damping_speed = 0.0);
ONLINESURG_INVALID_FIELD(HapticGuideOptions, "rate_hz", options.rate_hz = 0.0);
ONLINESURG_INVALID_FIELD(PredictorOptions, "acceleration_noise", options.acceleration_noise = 0.0);
ONLINESURG_INVALID_FIELD(ServoOptions, "lambda0", options.lambda0 = 0.0);
ONLINESURG_INVALID_FIELD(ServoSimulationOptions, "iterations", options.iterations = 0);
ONLINESURG_INVALID_FIELD(TremorFilterOptions, "cutoff_hz", options.cutoff_hz = 0.0);

// experiment
ONLINESURG_INVALID_FIELD(SimulatedPairOptions, "noise_sigma", options.noise_sigma = 2.0);

using AllOptionTypes = ::testing::Types<
    KalmanOptions, UndistortOptions, StereoDesignOptions, CheckOptions, GeneratorOptions,
    DecoderOptions, MultiIndexHashOptions, DecodingExperimentOptions, ProceduralOptions,
    RenderOptions, AlphaExpansionOptions, BeliefPropagationOptions, CostOptions, GcpOptions,
    SmoothnessOptions, PatternGcpOptions, RefinementOptions, SubpixelOptions, StereoOptions,
    CcdOptions, HistogramOptions, OctreeOptions, GlobalSearchOptions, RansacLineOptions,
    ShaftEndOptions, SyntheticOptions, MotionOptions, TrackerOptions, CodebookOptions,
    FeatureOptions, BaumWelchOptions, RecognizerOptions, JigsawsEvaluationOptions, SynthOptions,
    JigsawsOptions, PSplineOptions, CutPathOptions, OperatorOptions, CutSimulationOptions,
    GazeFilterOptions, GazeSimulationOptions, HandEyeOptions, PathFollowingOptions,
    HapticForceOptions, HapticGuideOptions, PredictorOptions, ServoOptions, ServoSimulationOptions,
    TremorFilterOptions, SimulatedPairOptions, LaparoscopeSequenceOptions, GaussianGestureOptions,
    SpottingNetworkOptions, GaussianBaumWelchOptions, JigsawsKinematicOptions,
    KinematicFeatureOptions, SpotterOptions, SpottingScoreOptions, SpottingStudyOptions,
    StructureExtractionOptions, SurfaceMarking>;
INSTANTIATE_TYPED_TEST_SUITE_P(All, OptionsDefaults, AllOptionTypes, OptionsName);

}  // namespace onlinesurg::testing
