// Fused coefficients, clip and roots pass (shared/fused.wgsl) with the knot insertion root finder.

#import shared/fused.wgsl
#import shared/knot_insertion.wgsl
