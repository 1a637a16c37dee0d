// Fused coefficients, clip and roots pass (shared/fused.wgsl) with the sign marching root finder.

#import shared/fused.wgsl
#import shared/sign_marching.wgsl
