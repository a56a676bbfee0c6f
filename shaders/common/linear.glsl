// The index of this invocation in a linear dispatch (`Pipeline::dispatch_linear`), whose
// workgroups may wrap onto a second row when there are more than one row holds.
uint linear_invocation() {
    return gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
}
