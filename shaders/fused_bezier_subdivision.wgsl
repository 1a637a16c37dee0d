// Fused coefficients, clip and roots pass (shared/fused.wgsl) with the bezier subdivision root finder.

#import shared/fused.wgsl
#import shared/bezier_subdivision.wgsl
