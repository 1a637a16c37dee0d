// Fused coefficients, clip and roots pass (shared/fused.wgsl) with the hybrid root finder.

#import shared/fused.wgsl
#import shared/hybrid.wgsl
